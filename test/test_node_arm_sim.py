"""arm_sim as a separate process over DDS: publishes the contract's topics at 1 kHz, refuses
non-finite commands, clips out-of-range ones, and drops a coil to 0 A on command timeout."""
import math

from diagnostic_msgs.msg import DiagnosticArray
from rosutil import needs_install
from sensor_msgs.msg import JointState, MagneticField
from std_msgs.msg import Float64

pytestmark = needs_install


def _diag_value(arrays, name, key):
    for arr in reversed(arrays):
        for st in arr.status:
            if st.name == name:
                return {kv.key: kv.value for kv in st.values}[key]
    return None


def test_arm_sim_topics_commands_and_timeout(ros):
    procs, probe = ros
    js = probe.collect(JointState, '/joint_states', 1000)
    field = probe.collect(MagneticField, '/mr_arm/clutch/joint1_pos/field', 1000)
    truth = probe.collect(JointState, '/mr_arm/ground_truth/effort', 1000)
    diags = probe.collect(DiagnosticArray, '/diagnostics')
    cmd = probe.publisher(Float64, '/mr_arm/clutch/joint1_pos/current_command')
    procs.start('arm_sim', params={'command_timeout_s': 0.1, 'seed': 3})
    assert probe.spin_until(lambda: len(js) > 50 and len(field) > 50, 20.0), 'no sensor data'

    # Rate: about 1 kHz over a second (the probe may miss a few; require > 800 Hz received).
    n0, t0 = len(js), probe.times['/joint_states'][-1]
    probe.spin_for(1.0)
    rate = (len(js) - n0) / (probe.times['/joint_states'][-1] - t0)
    assert rate > 800, rate
    assert js[-1].name == ['joint1', 'joint2', 'motor']
    assert js[-1].velocity[2] > 1.0, 'motor turning'
    cov = field[-1].magnetic_field_covariance
    assert cov[8] > 0 and all(c == 0 for i, c in enumerate(cov) if i != 8)
    base_torque = truth[-1].effort[2]          # joint1_pos clutch, no current

    # 1.5 A on joint1_pos: its true torque and the joint-1 load cell rise.
    for _ in range(400):
        cmd.publish(Float64(data=1.5))
        probe.spin_for(0.002)
    engaged = truth[-1].effort[2]
    assert engaged > base_torque + 1.0, (base_torque, engaged)
    assert js[-1].effort[0] > 1.0, 'load cell sees the positive joint torque'

    # Non-finite commands are refused (counted) and do not change the coil current.
    for _ in range(20):
        cmd.publish(Float64(data=math.nan))
        cmd.publish(Float64(data=1.5))
        probe.spin_for(0.002)
    # Out of range: clipped and counted.
    cmd.publish(Float64(data=1e6))
    probe.spin_until(lambda: _diag_value(diags, 'arm_sim: clutch joint1_pos', 'clipped') not in
                     (None, '0'), 3.0)
    assert int(_diag_value(diags, 'arm_sim: clutch joint1_pos', 'refused_non_finite')) >= 20
    assert int(_diag_value(diags, 'arm_sim: clutch joint1_pos', 'clipped')) >= 1

    # Timeout: no command for > 0.1 s -> coil to 0 A, torque decays toward the idle value.
    probe.spin_for(1.5)
    released = truth[-1].effort[2]
    assert released < base_torque + 0.25 * (engaged - base_torque), (base_torque, engaged, released)
    assert int(_diag_value(diags, 'arm_sim: clutch joint1_pos', 'timeouts')) >= 1
    assert procs.stop('arm_sim') == 0, 'clean exit on SIGINT'
