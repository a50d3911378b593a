"""The nodes' parameter declarations (``config/<node>.yaml``), readable without rclpy.

One declaration per parameter, in the spirit of ros2_controllers' generate_parameter_library::

    <node>:
      <name>:
        type: double            # bool | integer | double | string | string_array | double_array
        default: 0.1            # null: resolved by the node at start-up (the description says how)
        unit: s
        range: [0.0, 10.0]      # inclusive bounds (either may be null); numbers only
        gt: 0.0                 # strictly greater than (with or instead of range's lower bound)
        choices: [a, b]         # strings only
        read_only: false        # default true: start-up only (``ros2 param set`` is refused)
        description: ...

The nodes declare from this (nodes/common.py: description, range and read-only for
``ros2 param describe``), check every value with :meth:`ParamDecl.check` at start-up and at every
``ros2 param set``, and ``config/arm_params.yaml`` (the params file of all four nodes) is generated
from it (:func:`params_file_text`).
"""
from __future__ import annotations

import array
import math
from dataclasses import dataclass

from .config import ConfigError, config_path, load_yaml

NODES = ('arm_sim', 'torque_controller', 'torque_reference', 'bag_recorder')
TYPES = ('bool', 'integer', 'double', 'string', 'string_array', 'double_array')
_KEYS = {'type', 'default', 'unit', 'range', 'gt', 'choices', 'read_only', 'description'}


class ParameterValueError(ValueError):
    """A value a declaration refuses; the message names the parameter and the rule."""


@dataclass(frozen=True)
class ParamDecl:
    name: str
    type: str
    default: object
    description: str
    unit: str = ''
    lo: float | None = None          # inclusive lower bound
    hi: float | None = None          # inclusive upper bound
    gt: float | None = None          # exclusive lower bound
    choices: tuple | None = None
    read_only: bool = True

    def rule(self) -> str:
        """The constraint in words, e.g. '> 0 and <= 10 s' or 'one of: adaptive, pid'."""
        def g(v):
            return str(v) if isinstance(v, int) else f'{v:g}'
        if self.choices is not None:
            return 'one of: ' + ', '.join(map(str, self.choices))
        parts = []
        if self.gt is not None:
            parts.append(f'> {g(self.gt)}')
        if self.lo is not None and (self.gt is None or self.lo > self.gt):
            parts.append(f'>= {g(self.lo)}')
        if self.hi is not None:
            parts.append(f'<= {g(self.hi)}')
        text = ' and '.join(parts)
        return f'{text} {self.unit}'.strip() if text else ''

    def check(self, value):
        """The value as the node uses it (an integer where a double is declared becomes a
        float); ParameterValueError naming the parameter and the rule otherwise."""
        t = self.type
        if t == 'double' and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if t == 'double_array' and isinstance(value, array.array):    # as rclpy gives it
            value = list(value)
        if t == 'double_array' and isinstance(value, (list, tuple)):
            value = [float(x) if isinstance(x, int) and not isinstance(x, bool) else x
                     for x in value]
        ok = {'bool': lambda v: isinstance(v, bool),
              'integer': lambda v: isinstance(v, int) and not isinstance(v, bool),
              'double': lambda v: isinstance(v, float),
              'string': lambda v: isinstance(v, str),
              'string_array': lambda v: isinstance(v, (list, tuple)) and
              all(isinstance(x, str) for x in v),
              'double_array': lambda v: isinstance(v, (list, tuple)) and
              all(isinstance(x, float) and math.isfinite(x) for x in v)}[t](value)
        if not ok:
            raise ParameterValueError(f'{self.name}: must be of type {t}, got {value!r}')
        if t in ('integer', 'double'):
            if not math.isfinite(value) or \
                    (self.gt is not None and not value > self.gt) or \
                    (self.lo is not None and not value >= self.lo) or \
                    (self.hi is not None and not value <= self.hi):
                raise ParameterValueError(f'{self.name}: must be {self.rule()}, got {value!r}')
        if self.choices is not None and value not in self.choices:
            raise ParameterValueError(f'{self.name}: must be {self.rule()}, got {value!r}')
        return list(value) if t.endswith('_array') else value

    @property
    def settable(self) -> bool:
        return not self.read_only


def _decl(node: str, name: str, d: dict, path) -> ParamDecl:
    where = f'{path}: {node}.{name}'
    if not isinstance(d, dict):
        raise ConfigError(f'{where}: must be a mapping (type, default, description, ...)')
    unknown = set(d) - _KEYS
    if unknown:
        raise ConfigError(f'{where}: unknown keys {sorted(unknown)} (known: {sorted(_KEYS)})')
    if d.get('type') not in TYPES:
        raise ConfigError(f'{where}.type: must be one of {TYPES}, got {d.get("type")!r}')
    if not isinstance(d.get('description'), str) or not d['description'].strip():
        raise ConfigError(f'{where}.description: missing')
    rng = d.get('range', [None, None])
    if not (isinstance(rng, list) and len(rng) == 2):
        raise ConfigError(f'{where}.range: must be [low, high] (null for none)')
    num = d['type'] in ('integer', 'double')

    def bound(v, what):
        # PyYAML reads 1.0e5 (no exponent sign) as a string
        if v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)):
            return v
        try:
            return float(v)
        except (TypeError, ValueError):
            raise ConfigError(f'{where}.{what}: must be a number or null, got {v!r}') from None
    rng = [bound(rng[0], 'range'), bound(rng[1], 'range')]
    d = {**d, 'gt': bound(d.get('gt'), 'gt')}
    if (rng != [None, None] or d.get('gt') is not None) and not num:
        raise ConfigError(f'{where}: range/gt apply to integer and double parameters only')
    choices = d.get('choices')
    if choices is not None and (d['type'] != 'string' or not isinstance(choices, list)):
        raise ConfigError(f'{where}.choices: a list, for string parameters only')
    decl = ParamDecl(name=name, type=d['type'], default=d.get('default'),
                     description=' '.join(d['description'].split()), unit=str(d.get('unit', '')),
                     lo=rng[0], hi=rng[1], gt=d.get('gt'),
                     choices=tuple(choices) if choices is not None else None,
                     read_only=bool(d.get('read_only', True)))
    if decl.default is not None:
        try:
            decl.check(decl.default)
        except ParameterValueError as exc:
            raise ConfigError(f'{where}.default: {exc}') from exc
    return decl


def declarations(node: str) -> dict[str, ParamDecl]:
    """{name: ParamDecl} of ``config/<node>.yaml``, in file order."""
    path = config_path(f'{node}.yaml')
    data = load_yaml(path)
    if not isinstance(data, dict) or not isinstance(data.get(node), dict):
        raise ConfigError(f'{path}: {node}: missing (a mapping of parameter declarations)')
    return {name: _decl(node, name, d, path) for name, d in data[node].items()}


def params_file_text() -> str:
    """config/arm_params.yaml: every node's defaults in the ROS 2 params-file format, each with
    its unit, rule and description as a comment. A default the node resolves at start-up is a
    comment only (setting it there overrides the resolution)."""
    import yaml
    lines = ['# The four nodes\' parameters in the ROS 2 params-file format',
             '# (`--ros-args --params-file`, or a launch file\'s params file). Generated from the',
             '# declarations in config/<node>.yaml by `mr_arm params --write`; a test checks it.',
             '# /**/<node>: the node of that name in any namespace (a namespaced arm too).']
    for node in NODES:
        lines += [f'/**/{node}:', '  ros__parameters:']
        for name, d in declarations(node).items():
            rule = d.rule()
            note = f'{d.unit}; ' if d.unit and not rule else ''
            note += f'{rule}; ' if rule else ''
            note += '' if d.read_only else 'settable at run time; '
            note += d.description
            value = yaml.safe_dump(d.default, default_flow_style=True).strip()
            if value.endswith('...'):
                value = value[:-3].strip()
            prefix = '    # ' if d.default is None else '    '
            lines.append(f'{prefix}{name}: {value if d.default is not None else "<resolved>"}'
                         f'  # {note}')
    return '\n'.join(lines) + '\n'
