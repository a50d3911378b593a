"""The joint-level fail-safe over ROS: one field topic of joint 1 silenced for 0.3 s (a relay
in the test stops forwarding it) takes both joint-1 clutches to 0 A, and joint 1 falls to
within 0.2 N*m of the remanent torque `mr_arm characterize` reports at zero current; joint 2
keeps its loop."""
import numpy as np
from rosutil import needs_install
from sensor_msgs.msg import JointState, MagneticField
from std_msgs.msg import Float64

from mr_actuator_ros import cdr
from mr_actuator_ros.experiments.characterize import characterize
from mr_actuator_ros.model import load_plant_params

pytestmark = needs_install
SILENT = '/mr_arm/clutch/joint1_neg/field'
RELAY = '/relay/joint1_neg/field'
SILENCE_S = 0.3


def test_one_silenced_field_leaves_joint1_passive(ros):
    procs, probe = ros
    remanent = max(characterize(load_plant_params(), c, freqs_hz=[1.0])[0][0]['remanent_torque_nm']
                   for c in ('joint1_pos', 'joint1_neg'))
    relay = probe.node.create_publisher(MagneticField, RELAY, 10)
    state = {'forward': True}

    def forward(raw):
        if state['forward']:
            relay.publish(raw)
    probe.node.create_subscription(MagneticField, SILENT, forward, 10, raw=True)
    truth = probe.collect(JointState, '/mr_arm/ground_truth/effort', 20000, raw=True)
    currents = probe.collect(Float64, '/mr_arm/clutch/joint1_pos/current_command', 20000, raw=True)
    procs.start('arm_sim')
    procs.start('torque_controller', '--ros-args', '-r', f'{SILENT}:={RELAY}',
                params={'supervisor': False})
    sp = probe.publisher(Float64, '/mr_arm/joint1/torque_setpoint')
    sp2 = probe.publisher(Float64, '/mr_arm/joint2/torque_setpoint')
    assert probe.spin_until(lambda: sp.get_subscription_count() >= 1 and len(truth) > 500, 30.0)
    for _ in range(10):
        sp.publish(Float64(data=6.0))
        sp2.publish(Float64(data=2.0))
        probe.spin_for(0.05)
    probe.spin_for(2.0)

    def joints(msgs):
        rows = [cdr.joint_state(m) for m in msgs]
        return np.array([r[0] for r in rows]), np.array([r[4][:2] for r in rows])
    t, j = joints(truth[-300:])
    assert abs(np.mean(j[:, 0]) - 6.0) < 1.0, np.mean(j[:, 0])     # carrying 6 N*m
    n_truth, n_cur = len(truth), len(currents)
    state['forward'] = False
    probe.spin_for(SILENCE_S)
    state['forward'] = True
    probe.spin_for(0.5)
    t, j = joints(truth[n_truth:])
    t = t - t[0]
    # stale after field_timeout_s (0.1 s): from then to the end of the silence, joint 1 passive
    passive = (t > 0.1 + 0.1) & (t < SILENCE_S)
    assert passive.sum() > 30, passive.sum()
    assert np.max(np.abs(j[passive, 0])) < remanent + 0.2, (np.max(np.abs(j[passive, 0])), remanent)
    assert np.min(j[passive, 1]) > 1.0                             # joint 2 still at its 2 N*m
    i_pos = np.array([cdr.float64(m) for m in currents[n_cur:]])
    assert (i_pos == 0.0).sum() > 30                               # the fresh clutch at 0 A too
    # fresh again: joint 1 back at its setpoint
    probe.spin_for(1.5)
    t, j = joints(truth[-300:])
    assert abs(np.mean(j[:, 0]) - 6.0) < 1.0
