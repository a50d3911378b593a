"""QoS profiles as rosbag2 records them (pure: no rclpy).

rosbag2 (Jazzy, metadata version 9, ``rosbag2_storage/src/rosbag2_storage/qos.cpp``) stores the
publishers' offered QoS as a list of maps with the policy names of ``rmw_qos_*_to_str``
(``keep_last``, ``reliable``, ``volatile``, ``automatic`` ...) and durations as ``{sec, nsec}``
(infinite = ``{sec: 9223372036, nsec: 854775807}``, RMW_DURATION_INFINITE). The MCAP channel
metadata ``offered_qos_profiles`` holds that list as a YAML string; metadata.yaml (v9) holds the
list itself.

A profile here is a plain dict; :func:`qos_from_profile` turns an rclpy ``QoSProfile`` (or any
object with the same attributes) into one without importing rclpy.
"""
from __future__ import annotations

from typing import Any
from collections.abc import Iterable

import yaml

HISTORY = {0: 'system_default', 1: 'keep_last', 2: 'keep_all', 3: 'unknown'}
RELIABILITY = {0: 'system_default', 1: 'reliable', 2: 'best_effort', 3: 'unknown',
               4: 'best_available'}
DURABILITY = {0: 'system_default', 1: 'transient_local', 2: 'volatile', 3: 'unknown',
              4: 'best_available'}
LIVELINESS = {0: 'system_default', 1: 'automatic', 3: 'manual_by_topic', 4: 'unknown',
              5: 'best_available'}
INFINITE_NS = 9223372036854775807   # RMW_DURATION_INFINITE in ns


def duration_dict(ns: int) -> dict[str, int]:
    """Duration in ns -> rosbag2's ``{sec, nsec}``."""
    ns = int(ns)
    if ns < 0 or ns >= INFINITE_NS:
        ns = INFINITE_NS
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def _policy(value: Any, names: dict[int, str]) -> str:
    v = getattr(value, 'value', value)
    if isinstance(v, str):
        return v.lower()
    return names.get(int(v), 'unknown')


def _ns(d: Any) -> int:
    if d is None:
        return INFINITE_NS
    if hasattr(d, 'nanoseconds'):
        return int(d.nanoseconds)
    return int(d)


def qos_from_profile(profile: Any) -> dict[str, Any]:
    """rclpy ``QoSProfile``-like object -> rosbag2 v9 QoS dict."""
    return {
        'history': _policy(profile.history, HISTORY),
        'depth': int(profile.depth),
        'reliability': _policy(profile.reliability, RELIABILITY),
        'durability': _policy(profile.durability, DURABILITY),
        'deadline': duration_dict(_ns(profile.deadline)),
        'lifespan': duration_dict(_ns(profile.lifespan)),
        'liveliness': _policy(profile.liveliness, LIVELINESS),
        'liveliness_lease_duration': duration_dict(_ns(profile.liveliness_lease_duration)),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def default_qos(depth: int = 10) -> dict[str, Any]:
    """rclcpp's default publisher profile (keep_last 10, reliable, volatile) as a dict."""
    inf = duration_dict(INFINITE_NS)
    return {'history': 'keep_last', 'depth': depth, 'reliability': 'reliable',
            'durability': 'volatile', 'deadline': dict(inf), 'lifespan': dict(inf),
            'liveliness': 'system_default', 'liveliness_lease_duration': dict(inf),
            'avoid_ros_namespace_conventions': False}


def dump_qos_list(profiles: Iterable[dict[str, Any]]) -> str:
    """List of QoS dicts -> the YAML string of the MCAP channel metadata (``''`` if empty)."""
    items = [dict(p) for p in profiles]
    if not items:
        return ''
    return yaml.safe_dump(items, sort_keys=False, default_flow_style=False).strip()


def load_qos_list(value: Any) -> list[dict[str, Any]]:
    """YAML string (channel metadata, metadata.yaml v4..8) or list (v9) -> list of dicts.

    Integer policies of metadata versions <= 8 are turned into the v9 names."""
    if value in (None, ''):
        return []
    items = yaml.safe_load(value) if isinstance(value, str) else value
    if not isinstance(items, list):
        raise ValueError(f'offered_qos_profiles: expected a list, got {type(items).__name__}')
    out = []
    for it in items:
        d = dict(it)
        for key, names in (('history', HISTORY), ('reliability', RELIABILITY),
                           ('durability', DURABILITY), ('liveliness', LIVELINESS)):
            if key in d and not isinstance(d[key], str):
                d[key] = names.get(int(d[key]), 'unknown')
        out.append(d)
    return out


def adapt_request_to_offers(offers: list[dict[str, Any]]) -> dict[str, str]:
    """Subscription reliability/durability that connects to every offer (rosbag2's
    ``Rosbag2QoS::adapt_request_to_offers``): reliable only if all offer reliable, transient_local
    only if all offer it; otherwise best_effort / volatile. Also returns ``'warning'``
    ('' if none).
    """
    if not offers:
        return {'reliability': 'reliable', 'durability': 'volatile', 'warning': ''}
    n = len(offers)
    n_rel = sum(1 for o in offers if o.get('reliability') == 'reliable')
    n_tl = sum(1 for o in offers if o.get('durability') == 'transient_local')
    warn = []
    if 0 < n_rel < n:
        warn.append('some, but not all, publishers offer reliable: subscribing best_effort')
    if 0 < n_tl < n:
        warn.append('some, but not all, publishers offer transient_local: subscribing volatile')
    return {'reliability': 'reliable' if n_rel == n else 'best_effort',
            'durability': 'transient_local' if n_tl == n else 'volatile',
            'warning': '; '.join(warn)}
