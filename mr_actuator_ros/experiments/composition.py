"""How the simulated arm's two loop nodes are hosted: as two processes, or in one (arm_composed).

- ``separate``: arm_sim and torque_controller, one process each (the deployment a hardware
  driver keeps: the driver replaces arm_sim, the controller stays as it is).
- ``composed``: both nodes in one process on one executor (``ros2 run mr_actuator_ros
  arm_composed``, nodes/arm_composed.py): arm_sim hands each step's samples to the controller,
  and the controller its command back, by a call; the topics still go out for every other
  reader, but neither node subscribes to the other's (``controller_readers``).
- ``auto`` (the default): composed in lockstep (the same results to the bit, faster:
  docs/results.md), separate in realtime, the deployment a hardware driver keeps.

In one process a bare ``-p name:=value`` reaches both nodes. A parameter both declare (``mode``:
blocked|free for arm_sim, adaptive|pid for the controller) is given per node, as
``arm_sim.mode:=free`` / ``torque_controller.mode:=pid`` (``-p`` or a params file's ``/**``
section), or in a params file's node sections, exactly as for separate nodes.

No rclpy here (experiments/processes.py starts the executables).
"""
from __future__ import annotations

COMPOSITIONS = ('separate', 'composed')
DEFAULT_COMPOSITION = 'auto'
# the roles arm_composed hosts, by their default node names (their parameter prefixes)
ROLES = ('arm_sim', 'torque_controller')
COMPOSED_EXE = 'arm_composed'


def check(composition: str) -> str:
    if composition not in COMPOSITIONS:
        raise ValueError(f'composition: must be one of {", ".join(COMPOSITIONS)}, '
                         f'got {composition!r}')
    return composition


def resolve(composition: str, timing: str) -> str:
    """``composition`` (``auto``, ``separate`` or ``composed``) for a run of ``timing``."""
    if composition == 'auto':
        return 'composed' if timing == 'lockstep' else 'separate'
    return check(composition)


def controller_readers(composition: str) -> int:
    """The subscriptions to mr_arm/sensors the arm's own controller makes in ``composition``
    (composed: none, it takes them by a call)."""
    return 0 if check(composition) == 'composed' else 1


def scoped(role: str, params: dict | None) -> dict:
    """``params`` of one role as arm_composed takes them on its command line: ``role.name``."""
    return {f'{role}.{k}': v for k, v in (params or {}).items()}


def start_arm(procs, composition: str, sim_params: dict | None, ctl_params: dict | None,
              ctl_first: bool = True, extra_args: tuple = ()) -> list[str]:
    """Start arm_sim and torque_controller in ``composition`` in ``procs`` (a ProcessSet);
    returns the keys of the processes started (``['arm_composed']``, or the two nodes in the
    order started: the controller first unless ``ctl_first`` is false)."""
    if check(composition) == 'composed':
        procs.start(COMPOSED_EXE, *extra_args, params={**scoped('arm_sim', sim_params),
                                                       **scoped('torque_controller', ctl_params)})
        return [COMPOSED_EXE]
    order = [('torque_controller', ctl_params), ('arm_sim', sim_params)]
    for exe, params in (order if ctl_first else order[::-1]):
        procs.start(exe, *extra_args, params=params)
    return [exe for exe, _ in (order if ctl_first else order[::-1])]


def arm_keys(procs) -> list[str]:
    """The keys of ``procs`` that host arm_sim or torque_controller."""
    return [k for k in (COMPOSED_EXE, 'torque_controller', 'arm_sim') if k in procs.procs]
