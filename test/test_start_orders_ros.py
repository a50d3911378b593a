"""A clean start in realtime, whatever the order and the namespace: arm_sim, torque_controller and
torque_reference started one after the other in each of three orders (each node up in the graph
before the next starts), in the root namespace and under one, with a reader on the setpoint
topic from the start (as bag_recorder is), so the reference streams before the controller has
its first field sample. The loops then start into a running stream: no supervisor trip in their
first 1.5 s of samples. (Before, the first fresh sample met the whole setpoint as error, and the
kick rang the blocked joint into a trip: benchmarks/bench_start_orders.py has the figures.)"""
import math

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rosutil import latest_status, needs_install, status_values
from sensor_msgs.msg import JointState

pytestmark = [pytest.mark.ros, needs_install]
ORDERS = {'reference': ('torque_reference', 'arm_sim', 'torque_controller'),
          'simulator': ('arm_sim', 'torque_controller', 'torque_reference'),
          'controller': ('torque_controller', 'arm_sim', 'torque_reference')}
PARAMS = {'torque_reference': {'scenario': '2dof_sine_1hz'}}
SAMPLES = 1500            # control samples judged after the fields went fresh (1.5 s at 1 kHz)


# the reference first always streams before the fields: in the fast suite; the other orders,
# which expose the race less often, in make test-long
def _times(log: str, text: str) -> list[float]:
    """The ROS times (s) of the log lines holding ``text`` ('[LEVEL] [sec.nsec] [node]: ...')."""
    return [float(line.split('] [', 2)[1].split(']', 1)[0]) for line in log.splitlines()
            if text in line and line.startswith('[')]


def _first_time(log: str, text: str, after: float = -math.inf) -> float:
    """The first such time after ``after``, or +inf."""
    return min((t for t in _times(log, text) if t > after), default=math.inf)


@pytest.mark.parametrize('namespace', ['/', '/arm5'])
@pytest.mark.parametrize('order', ['reference'] + [pytest.param(o, marks=pytest.mark.long)
                                                   for o in ORDERS if o != 'reference'])
def test_the_loops_start_into_a_running_stream_without_a_trip(ros, order, namespace):
    procs, probe = ros
    ns = '' if namespace == '/' else namespace
    loop = 'torque_controller: loop joint1_pos'
    diags = probe.collect(DiagnosticArray, f'{ns}/diagnostics', 100)
    # a reader of the stream from the start, as a recorder: the reference begins with it
    stream = probe.collect(JointState, f'{ns}/mr_arm/torque_setpoint', 10, raw=True, lossy=True)
    remap = ('--ros-args', '-r', f'__ns:={namespace}') if ns else ()
    def up(name):
        return (name, namespace) in probe.node.get_node_names_and_namespaces()
    for exe in ORDERS[order]:
        procs.start(exe, *remap, params=PARAMS.get(exe))
        assert probe.spin_until(lambda e=exe: up(e), 60.0), exe

    def samples():
        st = latest_status(diags, loop)
        return int(status_values(st)['control_samples']) if st is not None else -1

    def fresh():            # the loop's status is ERROR while its field is stale (or none yet)
        st = latest_status(diags, loop)
        return st is not None and 'stale' not in st.message
    log_of = (procs.log_dir / 'torque_controller.log').read_text
    assert probe.spin_until(fresh, 60.0), log_of()[-2000:]
    s0 = samples()
    assert probe.spin_until(lambda: samples() >= s0 + SAMPLES and len(stream) > 0, 60.0), \
        log_of()[-2000:]
    v = status_values(latest_status(diags, loop))
    # the start is judged up to the end of the run, or to the host's first stall after the start
    # (fields stale again: the hold's 0 A drop, then its return, are not the start; their trip
    # is a known defect, docs/measurements.md)
    log = log_of()
    stall_s = _first_time(log, 'field data stale', after=_first_time(log, 'field data fresh'))
    trips = [t for t in _times(log, 'supervisor tripped') if t < stall_s]
    assert not trips, log[-2000:]
    at_s = float(v['supervisor_tripped_at_s'])
    if math.isinf(stall_s):
        assert v['supervisor_trips'] == '0' and math.isnan(at_s), v
    else:
        assert math.isnan(at_s) or at_s >= stall_s, (v, stall_s)
    for exe in ORDERS[order]:
        assert procs.alive(exe), exe
