"""Loading and validating the package's YAML configuration (config/*.yaml).

Every config value carries its unit in its key name (``_m``, ``_a``, ``_hz``, ...) or in the
comment beside it, and its source. Validation errors name the file and the dotted key path, so a
malformed file is refused with a message a user can act on, e.g.::

    ConfigError: config/plant.yaml: clutches.joint1_pos.r_outer_m: must be > 0, got -0.01
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any
from collections.abc import Mapping

import yaml

PACKAGE = 'mr_actuator_ros'


class ConfigError(ValueError):
    """A configuration file or value is malformed; the message names the key."""


def config_dir() -> Path:
    """The directory holding the package's config/*.yaml.

    Order: ``$MR_ACTUATOR_CONFIG_DIR``; the source tree's ``config/`` (when running from a
    checkout); the installed ``share/mr_actuator_ros/config`` found through the ament index.
    """
    env = os.environ.get('MR_ACTUATOR_CONFIG_DIR')
    if env:
        return Path(env)
    src = Path(__file__).resolve().parent.parent / 'config'
    if src.is_dir():
        return src
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(PACKAGE)) / 'config'
    except Exception:  # noqa: BLE001 - any lookup failure means: not installed
        pass
    # Installed layout without AMENT_PREFIX_PATH: <prefix>/lib/python3.X/site-packages/pkg
    for parent in Path(__file__).resolve().parents:
        cand = parent / 'share' / PACKAGE / 'config'
        if cand.is_dir():
            return cand
    raise ConfigError(f'cannot find the {PACKAGE} config directory; set MR_ACTUATOR_CONFIG_DIR')


def config_path(name: str) -> Path:
    """Path of a shipped config file, e.g. ``config_path('plant.yaml')``."""
    return config_dir() / name


def load_yaml(path: str | os.PathLike) -> dict:
    """Read a YAML mapping; a missing file, bad YAML or a non-mapping top level is a
    ConfigError."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f'{path}: cannot read: {exc.strerror}') from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f'{path}: not valid YAML: {exc}') from exc
    if not isinstance(data, dict):
        raise ConfigError(f'{path}: top level must be a mapping, got {type(data).__name__}')
    return data


class Section:
    """A validated view of one mapping inside a config file, tracking its dotted path.

    ``sec.positive('r_outer_m')`` returns a float or raises ConfigError naming
    ``file: path.r_outer_m``. Checks: presence, a real finite number, and the bound asked for.
    """

    def __init__(self, data: Mapping[str, Any], path: str = '', source: str = '<config>'):
        if not isinstance(data, Mapping):
            raise ConfigError(f'{source}: {path or "<top>"}: must be a mapping, '
                              f'got {type(data).__name__}')
        self.data = data
        self.path = path
        self.source = str(source)

    def _key(self, key: str) -> str:
        return f'{self.path}.{key}' if self.path else key

    def error(self, key: str, msg: str) -> ConfigError:
        return ConfigError(f'{self.source}: {self._key(key)}: {msg}')

    def has(self, key: str) -> bool:
        return key in self.data

    def section(self, key: str) -> Section:
        if key not in self.data:
            raise self.error(key, 'missing key')
        return Section(self.data[key], self._key(key), self.source)

    def keys(self):
        return list(self.data.keys())

    def raw(self, key: str, default: Any = ...) -> Any:
        if key not in self.data:
            if default is ...:
                raise self.error(key, 'missing key')
            return default
        return self.data[key]

    def number(self, key: str, default: Any = ..., *, gt: float | None = None,
               ge: float | None = None, le: float | None = None,
               lt: float | None = None) -> float:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f'must be a number, got {value!r}')
        value = float(value)
        if not math.isfinite(value):
            raise self.error(key, f'must be finite, got {value}')
        if gt is not None and not value > gt:
            raise self.error(key, f'must be > {gt:g}, got {value:g}')
        if ge is not None and not value >= ge:
            raise self.error(key, f'must be >= {ge:g}, got {value:g}')
        if lt is not None and not value < lt:
            raise self.error(key, f'must be < {lt:g}, got {value:g}')
        if le is not None and not value <= le:
            raise self.error(key, f'must be <= {le:g}, got {value:g}')
        return value

    def positive(self, key: str, default: Any = ...) -> float:
        return self.number(key, default, gt=0.0)

    def nonneg(self, key: str, default: Any = ...) -> float:
        return self.number(key, default, ge=0.0)

    def integer(self, key: str, default: Any = ..., *, ge: int | None = None) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f'must be an integer, got {value!r}')
        if ge is not None and value < ge:
            raise self.error(key, f'must be >= {ge}, got {value}')
        return value

    def choice(self, key: str, options, default: Any = ...) -> str:
        value = self.raw(key, default)
        if value not in options:
            raise self.error(key, f'must be one of {sorted(options)}, got {value!r}')
        return value

    def boolean(self, key: str, default: Any = ...) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f'must be true or false, got {value!r}')
        return value


def load_section(path: str | os.PathLike) -> Section:
    """Load a YAML file as a top-level Section for validated access."""
    return Section(load_yaml(path), '', str(path))
