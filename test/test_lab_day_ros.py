"""A lab's day in one launch (`ros2 launch mr_actuator_ros arm.launch.xml record:=true`, whose
default is calibration:=auto), with the nodes started as the launch file starts them: the
controller calibrates the blocked arm from step 0 (calibrate_at_start), the reference's stream
begins at the loops' first sample after it (start_after_calibration; the controller waits for
it there), and the recorded bag analyses, from the reference's start, to the RMSE of the offline
twin that calibrates the same plant first (run_closed_loop calibrate_first) to the last digit.
The calibration file is that twin's, bit for bit."""
import xml.etree.ElementTree as ET
import pytest

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from rosutil import ROOT, needs_install, recorder_received

from mr_actuator_ros import cdr
from mr_actuator_ros.analysis.bag_analysis import analyze_bag
from mr_actuator_ros.control.calibration import file_sha256, load_calibration
from mr_actuator_ros.experiments.offline import run_deployed
from mr_actuator_ros.runtime.calibration import startup_calibration_samples
from mr_actuator_ros.scenarios import get_scenario

pytestmark = [pytest.mark.ros, needs_install]
SCENARIO, DURATION_S = '2dof_sine_1hz', 6.5


def _launch_params(node: str) -> dict:
    """The parameters arm.launch.xml gives ``node`` at calibration:=auto (checked here, so that
    this test starts what the launch file starts)."""
    root = ET.parse(f'{ROOT}/launch/arm.launch.xml').getroot()
    for n in root.iter('node'):
        if n.get('exec') == node:
            return {p.get('name'): p.get('value') for p in n.iter('param') if p.get('name')}
    raise KeyError(node)


def test_the_launch_file_wires_auto_calibration_so():
    ctl, ref, sim = (_launch_params(n)
                     for n in ('torque_controller', 'torque_reference', 'arm_sim'))
    assert ctl['calibrate_at_start'] == '$(var cal_auto)' and ctl['outputs'] == '$(var plant_mode)'
    assert 'n_ref' in ctl['await_setpoint_streams']
    assert ref['start_after_calibration'] == '$(var cal_auto)'
    assert sim['wait_for_setpoint_streams'] == '$(var n_sim_streams)'
    defaults = {a.get('name'): a.get('default')
                for a in ET.parse(f'{ROOT}/launch/arm.launch.xml').getroot().iter('arg')}
    assert defaults['calibration'] == 'auto'


@pytest.mark.long          # the default calibration's 73.5 s, then the run: ~60 s wall
@pytest.mark.timeout(1200)
def test_calibrate_then_compare_in_one_run_equals_the_offline_twin(ros, tmp_path):
    procs, probe = ros
    sc = get_scenario(SCENARIO)
    start_k = startup_calibration_samples(sc.dt_s)
    end_s = (start_k + round(DURATION_S / sc.dt_s)) * sc.dt_s
    clock = probe.collect(Clock, '/clock', 10, raw=True, lossy=True)
    diags = probe.collect(DiagnosticArray, '/diagnostics', 100)
    cal_file, bag = tmp_path / 'calibration.yaml', tmp_path / 'bag'
    sim = {'use_sim_time': True}
    # as arm.launch.xml at calibration:=auto, scenario 2dof_sine_1hz, record:=true
    procs.start('torque_controller', params={**sim, 'mode': 'adaptive', 'calibrate_at_start': True,
                                             'outputs': 'blocked', 'await_setpoint_streams': 1,
                                             'calibration_output': str(cal_file)})
    procs.start('bag_recorder', params={**sim, 'output': str(bag), 'scenario': SCENARIO})
    procs.start('torque_reference', params={**sim, 'scenario': SCENARIO, 'joint': 'joint1',
                                            'start_after_calibration': True,
                                            'wait_for_subscribers': 2, 'duration_s': DURATION_S})
    procs.start('arm_sim', params={'timing': 'lockstep', 'mode': 'blocked',
                                   'wait_for_subscribers': 2, 'wait_for_recorders': 1,
                                   'wait_for_clock_subscribers': 3,
                                   'wait_for_setpoint_streams': 0, 'end_time_s': end_s})
    end_ns = round((end_s - sc.dt_s) * 1e9)
    assert probe.spin_until(lambda: clock and cdr.stamp_ns(clock[-1]) >= end_ns, 900.0), \
        (procs.log_dir / 'arm_sim.log').read_text()[-2000:]
    # the recorder has taken every step's sample (its wall-clock /diagnostics say so)
    assert probe.spin_until(lambda: recorder_received(diags, '/mr_arm/sensors')
                            >= round(end_s / sc.dt_s), 60.0), diags[-1:]
    for name in ('torque_reference', 'bag_recorder', 'torque_controller', 'arm_sim'):
        assert procs.stop(name, timeout_s=20.0) == 0, name
    log = (procs.log_dir / 'torque_controller.log').read_text()
    assert 'calibrate_at_start: wrote' in log, log[-2000:]

    twin = run_deployed(SCENARIO, 'adaptive', 'paper', duration_s=DURATION_S, calibrate_first={})
    ours = load_calibration(cal_file, 'arm')
    for name, c in twin.calibration.clutches.items():
        assert ours.clutches[name].hall_zero_t == c.hall_zero_t
        np.testing.assert_array_equal(ours.clutches[name].tau_pa, c.tau_pa)
    result = analyze_bag(bag, settle_s=sc.settle_s)
    s = result.to_json()
    j1 = s['joints']['joint1']
    # the reference started at the loops' first sample after the calibration
    assert result.data.t0_ns == start_k * round(sc.dt_s * 1e9)
    assert j1['rmse_nm'] == twin.summary()['rmse_nm'], (j1['rmse_nm'], twin.summary()['rmse_nm'])
    assert j1['rmse_nm'] < 0.1
    assert (s['calibration']['source'] == 'file' and
            s['calibration']['sha256'] == file_sha256(cal_file))
    assert s['flags']['run_ok'], s['flags']['problems']
