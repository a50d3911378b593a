"""Message definitions and type hashes for rosbag2 MCAP schemas (pure: no rclpy).

rosbag2 (Jazzy, ``rosbag2_cpp/message_definitions/local_message_definition_source.cpp``) stores
one MCAP schema per message type with encoding ``ros2msg``: the type's ``.msg`` file text, then
each dependency (depth first, each once, dependencies of a file in sorted order) after a line
``"\\n" + "=" * 80 + "\\nMSG: pkg/Type\\n"``. The ``.msg`` files are found as
``<prefix>/share/<pkg>/msg/<Type>.msg`` for each prefix of ``AMENT_PREFIX_PATH``, falling back
to ``sys.prefix`` (a venv with the ROS wheels is laid out like a ROS install).

The type hash (REP-2011, ``RIHS01_<sha256 hex>``) is the one rosidl generated next to the
``.msg``: ``share/<pkg>/msg/<Type>.json`` key ``type_hashes``; rosbag2 records it as the channel
metadata ``topic_type_hash`` and the metadata.yaml ``type_description_hash``.
"""
from __future__ import annotations

import functools
import json
import os
import re
import sys
from pathlib import Path

DELIMITER = '=' * 80

# rosbag2's MSG_FIELD_TYPE_REGEX: the type word at the start of a (non-comment) line.
_FIELD_TYPE_RE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string'))
_NAME = r'[a-zA-Z][a-zA-Z0-9_]*'
_TYPE_RE = re.compile(rf'^({_NAME})/(?:({_NAME})/)?({_NAME})$')


class MessageDefinitionError(LookupError):
    """A message type's definition or hash cannot be found; the message names the type."""


def share_dirs() -> list[Path]:
    """The ``share`` directories searched, in order: AMENT_PREFIX_PATH entries, then sys.prefix."""
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    out: list[Path] = []
    for p in prefixes:
        d = Path(p) / 'share'
        if d not in out and d.is_dir():
            out.append(d)
    return out


def split_type(type_name: str) -> tuple[str, str, str]:
    """``'pkg/msg/Type'`` or ``'pkg/Type'`` -> ``(pkg, 'msg', Type)``; ValueError if bad."""
    m = _TYPE_RE.match(type_name)
    if not m:
        raise ValueError(f'message type {type_name!r}: expected "pkg/msg/Type" or "pkg/Type"')
    return m.group(1), m.group(2) or 'msg', m.group(3)


def normalize_type(type_name: str) -> str:
    """``'pkg/Type'`` -> ``'pkg/msg/Type'`` (the form rosbag2 writes as topic type/schema name)."""
    pkg, ns, name = split_type(type_name)
    return f'{pkg}/{ns}/{name}'


def _find_file(type_name: str, ext: str) -> Path:
    pkg, ns, name = split_type(type_name)
    for share in share_dirs():
        f = share / pkg / ns / f'{name}{ext}'
        if f.is_file():
            return f
    searched = ', '.join(str(s) for s in share_dirs()) or '(none)'
    raise MessageDefinitionError(
        f'{type_name}: no {pkg}/{ns}/{name}{ext} under the share directories {searched} '
        '(set AMENT_PREFIX_PATH to the install prefix that holds the package)')


@functools.cache
def _msg_text(type_name: str) -> str:
    return _find_file(type_name, '.msg').read_text(encoding='utf-8')


def _dependencies(text: str, package: str) -> list[str]:
    deps = set()
    for m in _FIELD_TYPE_RE.finditer(text):
        t = m.group(1)
        if t in _PRIMITIVES:
            continue
        deps.add(t if '/' in t else f'{package}/{t}')
    return sorted(deps)   # std::set<std::string> order, as rosbag2


@functools.cache
def message_definition(type_name: str) -> str:
    """Full ``ros2msg`` text of ``type_name`` with its dependencies, as rosbag2 writes it."""
    root = normalize_type(type_name)
    seen: set[str] = set()

    def append(t: str, depth: int) -> str:
        if depth <= 0:
            raise MessageDefinitionError(f'{root}: dependency recursion too deep at {t}')
        text = _msg_text(t)
        out = text
        for dep in _dependencies(text, split_type(t)[0]):
            if dep not in seen:
                seen.add(dep)
                out += f'\n{DELIMITER}\nMSG: {dep}\n' + append(dep, depth - 1)
        return out

    return append(root, 50)


@functools.cache
def type_hash(type_name: str) -> str:
    """REP-2011 hash ``RIHS01_<hex>`` of ``type_name`` from rosidl's ``<Type>.json``."""
    full = normalize_type(type_name)
    path = _find_file(full, '.json')
    try:
        doc = json.loads(path.read_text(encoding='utf-8'))
        for entry in doc['type_hashes']:
            if entry['type_name'] == full:
                return str(entry['hash_string'])
    except (ValueError, KeyError, TypeError) as exc:
        raise MessageDefinitionError(
            f'{full}: {path}: unreadable type description ({exc})') from exc
    raise MessageDefinitionError(f'{full}: {path}: no hash for {full} in type_hashes')


def type_hash_or_empty(type_name: str) -> str:
    """:func:`type_hash`, or ``''`` when the json is missing (rosbag2 then records '' too)."""
    try:
        return type_hash(type_name)
    except (MessageDefinitionError, ValueError):
        return ''
