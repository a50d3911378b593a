"""control: the paper's adaptive controller (eq. 6-16), the PID baseline, setpoint prefilter,
joint torque allocation and reference trajectories. Pure numpy/numba: no rclpy."""
from . import trajectories
from .adaptive import AdaptiveController, AdaptiveParams, RobustParams
from .allocator import AllocatorParams, JointTorqueAllocator
from .params import ControllerParams, load_controller_params, load_pid_gains
from .pid import PidController, PidGains, PidSettings
from .prefilter import PrefilterParams, SetpointPrefilter

__all__ = ['AdaptiveController', 'AdaptiveParams', 'RobustParams', 'PidController', 'PidGains',
           'PidSettings', 'SetpointPrefilter', 'PrefilterParams', 'JointTorqueAllocator',
           'AllocatorParams', 'trajectories', 'load_controller_params', 'load_pid_gains',
           'ControllerParams']
