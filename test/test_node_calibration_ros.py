"""torque_controller's calibration_file, as a ROS user meets it: a malformed file stops the node
at start with an error naming the file and the problem; a good one is reported on /diagnostics;
at run time (rclpy's parameter client, what `ros2 param set` uses) a file that does not load is
refused with the reason and the curve in use stays, a good one is applied and reported."""
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosutil import latest_status, needs_install, status_values

from mr_actuator_ros.control.calibration import file_sha256, load_calibration
from mr_actuator_ros.experiments.calibrate import calibrate

pytestmark = [pytest.mark.ros, needs_install]
# the procedure's short settings (as test_calibrate_action_ros.py's): a curve the loops load, in
# a quarter of the default's time
SHORT = {'ramp_s': 1.5, 'demag_s': 0.5, 'zero_s': 0.1}


@pytest.fixture(scope='module')
def good(tmp_path_factory):
    """A calibration of the arm, made once for the module's tests."""
    path = tmp_path_factory.mktemp('calibration') / 'cal.yaml'
    calibrate('arm', **SHORT).save(path)
    return path


def test_malformed_calibration_file_stops_the_controller(ros, tmp_path, good):
    procs, _ = ros
    bad = tmp_path / 'cal.yaml'
    bad.write_text(good.read_text().replace('hall_zero_t:', 'hall_zer:', 1))
    p = procs.start('torque_controller', params={'calibration_file': str(bad)})
    # (made while that node starts, and a second one started beside it: each start costs a
    # second of CPU, the test waits for both)
    bench = tmp_path / 'bench.yaml'
    calibrate('bench', **SHORT).save(bench)
    p2 = procs.start('torque_controller', key='c2', params={'calibration_file': str(bench)})
    code = p.wait(60)
    log = (procs.log_dir / 'torque_controller.log').read_text()
    assert code != 0
    assert str(bad) in log and 'hall_zero_t' in log, log[-2000:]
    assert p2.wait(60) != 0
    assert "'bench' plant, not of the 'arm'" in (procs.log_dir / 'c2.log').read_text()


def test_calibration_reported_and_swapped_at_run_time(ros, tmp_path, good):
    procs, probe = ros
    procs.start('torque_controller', params={'calibration_file': str(good)})
    # another curve of the arm: the calibration's yield stress 2 % higher (made while the node
    # starts)
    other = tmp_path / 'other.yaml'
    cal = load_calibration(good, 'arm')
    for c in cal.clutches.values():
        c.tau_pa = 1.02 * c.tau_pa
    cal.save(other)
    diags = probe.collect(DiagnosticArray, '/diagnostics')

    def status():
        for arr in reversed(diags):
            for st in arr.status:
                if st.name.startswith('torque_controller'):
                    return st
        return None
    assert probe.spin_until(lambda: status() is not None, 60.0), 'no controller diagnostics'
    values = status_values(status())
    assert values['calibration'] == str(good)
    client = AsyncParameterClient(probe.node, 'torque_controller')
    assert client.wait_for_services(timeout_sec=20.0)
    fut = client.set_parameters([Parameter('calibration_file', value=str(tmp_path / 'x.yaml'))])
    assert probe.spin_until(fut.done, 20.0)
    result = fut.result().results[0]
    assert not result.successful and 'x.yaml: cannot read the calibration' in result.reason
    fut = client.get_parameters(['calibration_file'])
    assert probe.spin_until(fut.done, 20.0)
    assert fut.result().values[0].string_value == str(good)
    fut = client.set_parameters([Parameter('calibration_file', value=str(other))])
    assert probe.spin_until(fut.done, 20.0) and fut.result().results[0].successful
    assert probe.spin_until(lambda: status_values(latest_status(
        diags, status().name)).get('calibration_sha256') == file_sha256(other), 10.0)
