"""Lockstep simulated time over ROS: the installed executables as separate processes give the
offline runner's paper-platform result exactly, whatever else the machine is doing, and the
lockstep faults (a dead controller, a dead simulator) end passive and reported."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rosutil import (clutch_currents, latest_status, needs_install, recorder_received,
                     status_values)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from mr_actuator_ros.bag.reader import BagReader
from mr_actuator_ros.experiments.composition import COMPOSITIONS
from mr_actuator_ros.model import CLUTCHES
from mr_actuator_ros.experiments.offline import run_deployed
from mr_actuator_ros.tools.ros_experiment import run_over_ros

pytestmark = [pytest.mark.ros, needs_install]

SCENARIO = '2dof_sine_5hz'
DURATION_S = 5.0          # the scenario's 4 s settle window + 1 s (5 periods) measured
EXACT_NM = 1e-6           # issue 8: the bag's RMSE equals the offline runner's within 1e-6 N*m
BURN_S = 900.0            # the CPU burners end by themselves after this long at the latest


def _burners():
    """One busy-loop child per core at normal priority, bounded in time."""
    code = f'import time\nend = time.monotonic() + {BURN_S}\nwhile time.monotonic() < end: pass\n'
    return [subprocess.Popen([sys.executable, '-c', code], start_new_session=True)
            for _ in range(os.cpu_count() or 2)]


def _end(procs):
    for p in procs:
        if p.poll() is None:
            os.kill(p.pid, signal.SIGKILL)
        p.wait()


def _check_run(run, offline, bag_dir, name):
    """A lockstep run over ROS: every step taken and recorded, nothing dropped or faulted, and
    the offline runner's RMSE (measured and true) within EXACT_NM."""
    meta = yaml.safe_load((bag_dir / 'metadata.yaml').read_text())
    custom = meta['rosbag2_bagfile_information']['custom_data']
    for key in ('recorder_dropped', 'recorder_lost_upstream'):
        assert sum(json.loads(custom[key]).values()) == 0, (name, key, custom[key])
    assert run['lockstep']['lockstep_faults'] == 0, run['lockstep']
    assert run['lockstep']['extra_commands'] == 0, run['lockstep']
    assert run['lockstep']['steps'] == round(DURATION_S * 1000), run['lockstep']
    assert run['lockstep']['recorded_steps'] >= run['lockstep']['steps'], run['lockstep']
    assert abs(run['rmse_nm'] - offline['rmse_nm']) < EXACT_NM, (run['rmse_nm'], offline)
    assert abs(run['rmse_true_nm'] - offline['rmse_true_nm']) < EXACT_NM
    # within one tree (one numba cache) the figures are the offline run's to the bit
    assert (run['rmse_nm'], run['rmse_true_nm']) == (offline['rmse_nm'], offline['rmse_true_nm'])


# the adaptive loop's lockstep = offline is in the fast suite twice already (test_experiment_ros,
# calibrated, to the bit; test_a_reference_that_begins_late_holds_step_0 below, uncalibrated)
@pytest.mark.parametrize('composition', COMPOSITIONS)
@pytest.mark.parametrize('controller', [pytest.param('adaptive', marks=pytest.mark.long), 'pid'])
def test_lockstep_equals_offline(tmp_path, controller, composition):
    """Issue 8's property, on a quiet or busy host alike: the installed nodes in lockstep give
    the offline runner's result, in either composition (arm_sim and torque_controller as two
    processes or as arm_composed). The run is the scenario's settle window (4 s) plus 1 s
    measured, the shortest that the RMSE is defined on."""
    offline = run_deployed(SCENARIO, controller, 'paper', seed=0, duration_s=DURATION_S).summary()
    run = run_over_ros(SCENARIO, controller, DURATION_S, tmp_path, timing='lockstep',
                       composition=composition)
    assert run['composition'] == composition
    print(f"{controller}: offline {offline['rmse_nm']!r}, lockstep {run['rmse_nm']!r}; "
          f"{run['lockstep']['real_time_factor']} x real time")
    _check_run(run, offline, tmp_path / 'bag', 'lockstep')
    # a real result, not a trivial one: the loop tracks the 6 N*m sine
    assert 0.01 < run['rmse_nm'] < 0.5


@pytest.mark.long
@pytest.mark.parametrize('composition', COMPOSITIONS)
@pytest.mark.parametrize('controller', ['adaptive', 'pid'])
def test_lockstep_equals_offline_quiet_and_under_load(tmp_path, controller, composition):
    """The same twice, once beside one busy loop per core: the two runs give the same RMSE
    to the bit (the host's load changes nothing in lockstep), in either composition."""
    offline = run_deployed(SCENARIO, controller, 'paper', seed=0, duration_s=DURATION_S).summary()
    quiet = run_over_ros(SCENARIO, controller, DURATION_S, tmp_path / 'quiet', timing='lockstep',
                         composition=composition)
    burners = _burners()
    try:
        loaded = run_over_ros(SCENARIO, controller, DURATION_S, tmp_path / 'loaded',
                              timing='lockstep', composition=composition)
        assert all(p.poll() is None for p in burners), 'the burners ran through the whole run'
    finally:
        _end(burners)
    print(f"{controller}: offline {offline['rmse_nm']!r}, lockstep {quiet['rmse_nm']!r} (quiet), "
          f"{loaded['rmse_nm']!r} (2 CPU burners); speed "
          f"{quiet['lockstep']['real_time_factor']} / "
          f"{loaded['lockstep']['real_time_factor']} x real time")
    for run, name in ((quiet, 'quiet'), (loaded, 'loaded')):
        _check_run(run, offline, tmp_path / name / 'bag', name)
    assert quiet['rmse_nm'] == loaded['rmse_nm'], 'two lockstep runs give the same RMSE'
    assert 0.01 < quiet['rmse_nm'] < 0.5


def _start_lockstep(procs, probe, tmp_path, timeout_s):
    procs.start('torque_controller', params={'use_sim_time': True,
                                             'sim_watchdog_timeout_s': timeout_s})
    procs.start('bag_recorder', params={'use_sim_time': True, 'output': str(tmp_path / 'bag')})
    procs.start('arm_sim', params={'timing': 'lockstep', 'lockstep_timeout_s': timeout_s,
                                   'wait_for_subscribers': 2, 'wait_for_recorders': 1})
    sp = probe.publisher(Float64, '/mr_arm/joint1/torque_setpoint')
    assert probe.spin_until(lambda: sp.get_subscription_count() >= 1, 30.0)
    sp.publish(Float64(data=3.0))          # a Float64 setpoint: applies from the next step


def _sim_steps(diags) -> int:
    st = latest_status(diags, 'arm_sim: plant')
    return int(status_values(st)['steps']) if st is not None else -1


def test_lockstep_killed_controller_leaves_the_arm_passive_and_the_bag_whole(ros, tmp_path):
    procs, probe = ros
    diags = probe.collect(DiagnosticArray, '/diagnostics', 100)
    _start_lockstep(procs, probe, tmp_path, timeout_s=1.0)
    assert probe.spin_until(lambda: _sim_steps(diags) > 500, 60.0), 'lockstep did not start'
    st = latest_status(diags, 'arm_sim: plant')
    assert st.level == DiagnosticStatus.OK and status_values(st)['lockstep_faults'] == '0', st

    def recording_commands():
        rec = next((s for arr in reversed(diags) for s in arr.status
                    if s.name.startswith('bag_recorder')), None)
        v = status_values(rec) if rec is not None else {}
        return v.get('/mr_arm/current_command', 'received=0 ').split()[0] != 'received=0'
    # the recorder matches the controller's publishers in its own time (seconds on a loaded
    # machine): the commands are in the bag before the kill
    assert probe.spin_until(recording_commands, 30.0), 'the recorder records the commands'
    killed = time.monotonic()             # before the kill: a lower bound on its time
    procs.stop('torque_controller', sig=signal.SIGKILL)

    def faulted():
        s = latest_status(diags[-1:], 'arm_sim: plant')
        return s is not None and s.level == DiagnosticStatus.ERROR
    assert probe.spin_until(faulted, 30.0), 'arm_sim reports the lockstep fault'
    assert time.monotonic() - killed > 1.0 - 0.05, 'not before lockstep_timeout_s'
    n0 = _sim_steps(diags)

    def both_joints_faulted_and_stepping():
        v = status_values(latest_status(diags, 'arm_sim: plant'))
        return int(v['lockstep_faults']) == 2 and int(v['steps']) > n0
    # both joints' streams time out (each after lockstep_timeout_s), and the plant steps on
    assert probe.spin_until(both_joints_faulted_and_stepping, 30.0), \
        status_values(latest_status(diags, 'arm_sim: plant'))
    st = latest_status(diags, 'arm_sim: plant')
    v = status_values(st)
    assert st.level == DiagnosticStatus.ERROR and int(v['lockstep_faults']) == 2, v  # both joints
    assert int(v['steps']) > n0, 'the simulation steps on'
    assert int(v['lockstep_fault_steps']) > 0
    for c in CLUTCHES:
        cs = status_values(latest_status(diags, f'arm_sim: clutch {c}'))
        assert float(cs['command_a']) == 0.0, (c, cs)
    assert procs.stop('bag_recorder') == 0
    bag = BagReader(tmp_path / 'bag')             # the bag is whole: summary and messages
    topics = {m.topic for m in bag.messages()}
    assert '/mr_arm/sensors' in topics and '/mr_arm/current_command' in topics
    from mcap.reader import make_reader            # an independent reader agrees
    mcaps = sorted((tmp_path / 'bag').glob('*.mcap'))
    with open(mcaps[0], 'rb') as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics.message_count > 1000
    assert procs.stop('arm_sim') == 0


def test_lockstep_killed_simulator_trips_the_controller_watchdog(ros, tmp_path):
    procs, probe = ros
    diags = probe.collect(DiagnosticArray, '/diagnostics', 100)
    _start_lockstep(procs, probe, tmp_path, timeout_s=1.0)
    assert probe.spin_until(lambda: _sim_steps(diags) > 500, 60.0), 'lockstep did not start'
    cmds = probe.collect(JointState, '/mr_arm/current_command', 1000, raw=True)
    n = len(cmds)
    procs.stop('arm_sim', sig=signal.SIGKILL)

    def error():
        st = [latest_status(diags[-1:], f'torque_controller: loop {c}') for c in CLUTCHES]
        return all(s is not None and s.level == DiagnosticStatus.ERROR for s in st)
    assert probe.spin_until(error, 30.0), 'the controller reports the dead simulation'
    # the watchdog commands 0 A every 0.1 s: the streams end in zeros (a probe slowed by the
    # host may still be taking the last real commands first)
    def zeros_last():
        return len(cmds) - n >= 5 and all(
            [clutch_currents(r)[c] for r in cmds[-5:]] == [0.0] * 5 for c in CLUTCHES)
    assert probe.spin_until(zeros_last, 20.0), [clutch_currents(r) for r in cmds[-5:]]
    assert procs.stop('torque_controller') == 0
    assert procs.stop('bag_recorder') == 0


def _log_time(log, text) -> float:
    """The epoch stamp of the first line of a process log holding ``text``."""
    line = next(line for line in log.read_text().splitlines() if text in line)
    return float(line.split('] [', 1)[1].split(']', 1)[0])


def test_a_reference_that_begins_late_holds_step_0(ros, tmp_path):
    """The start-up race of issue 21 (1 launch in 5: the stream began 2.3 s after step 0). Here
    the reference's stream begins late on purpose: it awaits a fourth subscriber, the test's,
    which comes 2 s after everything else is up. arm_sim (wait_for_setpoint_streams 1) holds
    step 0 until the stream has begun, so the bag holds it from step 0, nothing is lost, and the
    RMSE is the offline runner's."""
    from mr_actuator_ros.analysis.bag_analysis import analyze_bag
    procs, probe = ros
    offline = run_deployed(SCENARIO, 'adaptive', 'paper', seed=0, duration_s=DURATION_S).summary()
    diags = probe.collect(DiagnosticArray, '/diagnostics', 100)
    sim = {'use_sim_time': True}
    procs.start('torque_controller', params={**sim, 'mode': 'adaptive', 'pid_scenario': SCENARIO})
    procs.start('bag_recorder', params={**sim, 'output': str(tmp_path / 'bag'),
                                        'custom_data': [f'scenario={SCENARIO}',
                                                        'controller=adaptive']})
    procs.start('torque_reference', params={**sim, 'scenario': SCENARIO, 'joint': 'joint1',
                                            'duration_s': DURATION_S, 'wait_for_subscribers': 4})
    procs.start('arm_sim', params={'seed': 0, 'mode': 'blocked', 'timing': 'lockstep',
                                   'end_time_s': DURATION_S, 'wait_for_subscribers': 2,
                                   'wait_for_recorders': 1, 'wait_for_clock_subscribers': 3,
                                   'wait_for_setpoint_streams': 1})
    node, logs = probe.node, procs.log_dir
    # every other start condition met: the sample topics' and /clock's readers, the commands
    assert probe.spin_until(lambda: node.count_subscribers('/mr_arm/sensors') >= 2
                            and node.count_subscribers('/clock') >= 3
                            and node.count_publishers('/mr_arm/current_command') >= 1
                            and node.count_subscribers('/mr_arm/torque_setpoint') >= 3, 60.0)
    probe.spin_for(2.0)        # on purpose: the test's subscriber comes 2 s after the rest
    assert 'lockstep started' not in (logs / 'arm_sim.log').read_text(), 'step 0 held'
    assert 'stamped stream started' not in (logs / 'torque_reference.log').read_text()
    probe.collect(JointState, '/mr_arm/torque_setpoint', 100, raw=True, lossy=True)
    assert probe.spin_until(lambda: 'end_time_s reached' in (logs / 'arm_sim.log').read_text(),
                            120.0), 'the lockstep ran to its end'
    began = _log_time(logs / 'torque_reference.log', 'stamped stream started')
    assert _log_time(logs / 'arm_sim.log', 'lockstep started') > began
    # the recorder has taken every step's sample (its wall-clock /diagnostics say so)
    assert probe.spin_until(lambda: recorder_received(diags, '/mr_arm/sensors')
                            >= round(DURATION_S * 1000), 60.0), diags[-1:]
    for key in ('torque_reference', 'bag_recorder', 'torque_controller', 'arm_sim'):
        assert procs.stop(key, timeout_s=20.0) == 0, key
    meta = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    custom = meta['rosbag2_bagfile_information']['custom_data']
    for key in ('recorder_dropped', 'recorder_lost_upstream'):
        assert sum(json.loads(custom[key]).values()) == 0, (key, custom[key])
    result = analyze_bag(tmp_path / 'bag')
    assert result.data.setpoints['joint1'].t_ns[0] == 0, 'the stream from step 0'
    rmse = result.to_json()['joints']['joint1']['rmse_nm']
    assert abs(rmse - offline['rmse_nm']) < EXACT_NM, (rmse, offline['rmse_nm'])
