"""Real-time scheduling for the 1 kHz processes (no rclpy): SCHED_FIFO for every thread of this
process, as ros2_control's controller_manager does for its update loop (its ``thread_priority``
parameter, default 50).

A time-shared 1 kHz loop shares the CPU with whatever else runs (late ticks, stale samples:
docs/measurements.md "Realtime mode"); under SCHED_FIFO it pre-empts time-shared work, as on the
real arm's computer. Needs CAP_SYS_NICE (root, or ``rtprio`` in /etc/security/limits.conf); where
it is refused the process keeps running time-shared and says so.
"""
from __future__ import annotations

import os


def _check(name: str, priority) -> None:
    if not isinstance(priority, int) or isinstance(priority, bool) or not 0 <= priority <= 99:
        raise ValueError(f'{name}: must be an integer 0..99 (0 = time-shared), got {priority!r}')


def _set_fifo(priority: int, dds_only: bool) -> int:
    """SCHED_FIFO at ``priority`` for this process's threads (only the middleware's ``dds.*``
    ones with ``dds_only``); returns how many were set. PermissionError when refused."""
    try:
        tids = [int(t) for t in os.listdir('/proc/self/task')]
    except OSError:
        tids = [0]
    n = 0
    for tid in tids:
        if dds_only:
            try:
                with open(f'/proc/self/task/{tid}/comm') as f:
                    if not f.read().startswith('dds.'):
                        continue
            except OSError:
                continue                # a thread that ended meanwhile
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
            n += 1
        except ProcessLookupError:
            pass                        # a thread that ended meanwhile
    return n


def fifo_threads(priority: int) -> tuple[bool, str]:
    """Put every thread of this process (the executor and the DDS threads) under SCHED_FIFO at
    ``priority`` (1..99; 0 = leave the scheduling as it is). Threads started later inherit it
    from the thread that starts them. Returns (applied, a sentence for the log/diagnostics)."""
    _check('thread_priority', priority)
    if priority == 0:
        return False, 'SCHED_OTHER (thread_priority 0)'
    if not hasattr(os, 'sched_setscheduler'):
        return False, 'SCHED_OTHER (no sched_setscheduler on this platform)'
    try:
        _set_fifo(priority, dds_only=False)
    except PermissionError as exc:
        return False, (f'SCHED_OTHER: SCHED_FIFO {priority} refused ({exc.strerror}); '
                       'grant CAP_SYS_NICE or an rtprio limit for real-time timing')
    return True, f'SCHED_FIFO {priority}'


def current_policy() -> str:
    """The scheduling policy of the calling thread, for diagnostics."""
    policy = os.sched_getscheduler(0)
    names = {os.SCHED_OTHER: 'SCHED_OTHER', os.SCHED_FIFO: 'SCHED_FIFO', os.SCHED_RR: 'SCHED_RR'}
    return f'{names.get(policy, policy)} {os.sched_getparam(0).sched_priority}'


def fifo_middleware_threads(priority: int) -> tuple[bool, str]:
    """SCHED_FIFO at ``priority`` for the middleware's threads of this process only (Fast DDS
    names them ``dds.*``: the shared-memory and UDP receivers, the event thread), the Python
    threads left as they are. For the recorder: its receivers only copy samples into the readers'
    histories and should not wait behind the 1 kHz processes. Off by default (a wake-up per
    sample, docs/measurements.md); the lockstep experiment's niced recorder uses it."""
    _check('dds_thread_priority', priority)
    if priority == 0 or not hasattr(os, 'sched_setscheduler'):
        return False, 'middleware threads SCHED_OTHER'
    try:
        n = _set_fifo(priority, dds_only=True)
    except PermissionError as exc:
        return False, (f'middleware threads SCHED_OTHER: SCHED_FIFO {priority} refused '
                       f'({exc.strerror})')
    return n > 0, f'middleware threads ({n}) SCHED_FIFO {priority}'
