"""The nodes' parameter defaults (config/<node>.yaml, ROS 2 params-file format), readable without
rclpy: the nodes declare them, and the offline ``ros`` deployment reads the same values."""
from __future__ import annotations

from .config import ConfigError, config_path, load_yaml


def node_defaults(node: str) -> dict:
    """The ``ros__parameters`` mapping of ``config/<node>.yaml``."""
    path = config_path(f'{node}.yaml')
    data = load_yaml(path)
    try:
        params = data[node]['ros__parameters']
    except (KeyError, TypeError) as exc:
        raise ConfigError(f'{path}: {node}.ros__parameters: missing') from exc
    if not isinstance(params, dict):
        raise ConfigError(f'{path}: {node}.ros__parameters: must be a mapping')
    return params
