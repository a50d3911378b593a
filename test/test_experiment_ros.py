"""The main job over ROS: `run_over_ros` starts the installed arm_sim, torque_controller,
torque_reference and bag_recorder as separate processes (a ROS domain of their own, localhost),
records a running arm in lockstep (the default), and computes the summary from the bag, which
equals the offline paper-platform run. The bag is then checked the way a user would: with
`rosbags` (an independent reader) and `mcap_ros2`'s decoder — every topic, type and count
matches what the recorder reported, every message decodes — and the RMSE recomputed from it in a
few lines with `rosbags` equals the summary's within 1e-9. A realtime run (wall clocks) is
checked for its contract only: its figures depend on the host."""
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from bagutil import TS
from rosutil import aggregator_groups, needs_install

from mr_actuator_ros.control.calibration import load_calibration
from mr_actuator_ros.experiments.calibrate import calibrate
from mr_actuator_ros.model import CLUTCHES
from mr_actuator_ros.experiments.offline import run_deployed
from mr_actuator_ros.tools.ros_experiment import run_over_ros

pytestmark = [pytest.mark.ros, needs_install]
ROOT = Path(__file__).resolve().parents[1]
CONTRACT_TOPICS = {
    '/mr_arm/sensors': 'sensor_msgs/msg/JointState',
    '/joint_states': 'sensor_msgs/msg/JointState',
    '/mr_arm/ground_truth/effort': 'sensor_msgs/msg/JointState',
    '/mr_arm/torque_setpoint': 'sensor_msgs/msg/JointState',
    '/mr_arm/current_command': 'sensor_msgs/msg/JointState',
    '/mr_arm/controller_state': 'sensor_msgs/msg/JointState',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}


# Shorter than the default procedure (73.5 s simulated): 3 x 2.1 s, each phase long enough for
# its figures (a 1.0 s ramp leaves a field bin empty). Offline, the calibrated RMSE is then
# 0.0328 N*m (0.0339 with 2 s ramps, 1 s demagnetisation): the property is that the action's
# file is `mr_arm calibrate`'s and the run on it the offline twin's, not the fit's quality.
CALIBRATION = {'ramp_s': 1.5, 'demag_s': 0.5, 'zero_s': 0.1}
# the scenario's 4 s settle window and 0.5 s measured (500 samples): the RMSE's shortest run
DURATION_S = 4.5


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    """What a lab does: calibrate through the controller's ~/calibrate action, then run over
    ROS on that calibration (``calibration='auto'``). The file equals `mr_arm calibrate`'s."""
    out = tmp_path_factory.mktemp('ros_run')
    summary = run_over_ros('2dof_sine_1hz', 'adaptive', DURATION_S, out, calibration='auto',
                           calibration_settings=CALIBRATION)
    cal = calibrate('arm', **CALIBRATION)
    return out, summary, cal


def test_the_calibration_over_ros_is_the_offline_one(run):
    out, _, cal = run
    ours = load_calibration(out / 'calibration.yaml', 'arm')
    assert ours.procedure['source'] == 'torque_controller calibrate action'
    for name, c in cal.clutches.items():
        assert ours.clutches[name].hall_zero_t == c.hall_zero_t
        np.testing.assert_allclose(ours.clutches[name].tau_pa, c.tau_pa, rtol=0,
                                   atol=1e-9 * c.tau_pa.max())


def test_summary_keys_and_tracking(run):
    out, s, cal = run
    on_disk = json.loads((out / 'summary.json').read_text())
    assert on_disk == s
    for key in ('scenario', 'controller', 'rate_hz', 'duration_s', 'rmse_nm', 'rmse_true_nm',
                'settle_s', 'max_abs_current_a', 'saturated_fraction'):
        assert key in s, key
    assert s['scenario'] == '2dof_sine_1hz' and s['controller'] == 'adaptive'
    assert s['timing'] == 'lockstep' and s['lockstep']['ok'] is True, s['lockstep']
    assert s['calibration'] == str((out / 'calibration.yaml').resolve())
    # the bag reproduces the offline run on the paper's platform (same seed, gains, calibration)
    twin = run_deployed('2dof_sine_1hz', 'adaptive', 'paper', duration_s=DURATION_S,
                        calibration=cal).summary()
    assert s['rmse_nm'] == twin['rmse_nm'], (s['rmse_nm'], twin['rmse_nm'])
    assert s['rmse_true_nm'] == twin['rmse_true_nm']
    assert 0 < s['max_abs_current_a'] <= 3.0
    assert 0 < s['rmse_nm'] < 0.3, s
    uncal = run_deployed('2dof_sine_1hz', 'adaptive', 'paper', duration_s=DURATION_S).summary()
    assert s['rmse_nm'] < 0.5 * uncal['rmse_nm']          # the calibration is what lets it track


def test_bag_opens_in_independent_readers(run):
    out, _, _ = run
    bag = out / 'bag'
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['custom_data']['scenario'] == '2dof_sine_1hz'
    received = json.loads(info['custom_data']['recorder_received'])
    assert sum(json.loads(info['custom_data']['recorder_dropped']).values()) == 0
    in_meta = {t['topic_metadata']['name']: t['message_count']
               for t in info['topics_with_message_count']}
    assert in_meta == received
    with AnyReader([bag], default_typestore=TS) as ar:
        types = {c.topic: c.msgtype for c in ar.connections}
        counts = {c.topic: c.msgcount for c in ar.connections}
        n, stamps = 0, {'/mr_arm/sensors': [], '/joint_states': []}
        for conn, _, raw in ar.messages():
            msg = ar.deserialize(raw, conn.msgtype)
            if conn.topic in stamps:
                stamps[conn.topic].append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
            n += 1
    assert counts == received and n == sum(received.values())
    for topic, typ in CONTRACT_TOPICS.items():
        assert types.get(topic) == typ, topic
    # lockstep: every step's sample once from step 0 (stamped k * 1 ms), /joint_states at
    # every 10th step; the run's lockstep.ok says the same (test_summary_keys_and_tracking)
    sens, js = (np.sort(np.array(stamps[t], dtype=np.int64)) for t in stamps)
    assert sens[0] == 0 and js[0] == 0, ('the bag misses the head', sens[0], js[0])
    assert np.all(np.diff(sens) == 1_000_000), np.unique(np.diff(sens))
    assert len(sens) == round(DURATION_S * 1000), len(sens)
    assert np.all(np.diff(js) == 10_000_000), js[:3]
    n = 0
    for f in info['relative_file_paths']:
        with open(bag / f, 'rb') as fh:
            reader = make_reader(fh, decoder_factories=[DecoderFactory()])
            assert reader.get_header().profile == 'ros2'
            for _ in reader.iter_decoded_messages():
                n += 1
    assert n == sum(received.values())


def test_rmse_from_bag_by_hand_with_rosbags(run):
    """The stated rule (analysis.bag_loading) for a lockstep bag: header stamps (one simulated
    clock); desired = the stamped setpoints interpolated at each mr_arm/sensors stamp (here they
    fall on the same stamps); window from the first setpoint + settle to the last setpoint."""
    out, s, _ = run
    sp, js = [], []
    with AnyReader([out / 'bag'], default_typestore=TS) as ar:
        conns = [c for c in ar.connections
                 if c.topic in ('/mr_arm/sensors', '/mr_arm/torque_setpoint')]
        for c, _, raw in ar.messages(connections=conns):
            m = ar.deserialize(raw, c.msgtype)
            t = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
            if c.topic == '/mr_arm/sensors':
                js.append((t, m.position[list(m.name).index('joint1_load_cell')]))
            else:
                sp.append((t, m.effort[list(m.name).index('joint1')]))
    sp.sort()
    js.sort()
    t_sp = np.array([t for t, _ in sp])
    v_sp = np.array([v for _, v in sp])
    t_js = np.array([t for t, _ in js])
    lc = np.array([v for _, v in js])
    assert np.all(np.diff(t_js) == 1_000_000) and t_js[0] == 0, 'one sample per 1 ms step'
    win = (t_js >= t_sp[0] + round(s['settle_s'] * 1e9)) & (t_js <= t_sp[-1])
    desired = np.interp((t_js[win] - t_sp[0]).astype(float), (t_sp - t_sp[0]).astype(float), v_sp)
    rmse = float(np.sqrt(np.mean((desired - lc[win]) ** 2)))
    assert abs(rmse - s['rmse_nm']) < 1e-9


def test_realtime_run_keeps_its_contract(tmp_path):
    """Wall clocks: the run completes, every process stops cleanly, the bag holds the realtime
    topics; the accuracy is the host's, reported but not judged."""
    s = run_over_ros('2dof_sine_5hz', 'pid', 5.0, tmp_path, timing='realtime')
    assert s['timing'] == 'realtime' and s['lockstep'] is None
    # within the amplifier's range, A (0 where a starved host tripped the supervisor)
    assert 0.0 <= s['max_abs_current_a'] <= 3.0
    print(f"realtime RMSE {s['rmse_nm']} N*m (host-dependent: reported, not judged)")
    with AnyReader([tmp_path / 'bag'], default_typestore=TS) as ar:
        counts = {c.topic: c.msgcount for c in ar.connections}
    assert counts.get('/mr_arm/torque_setpoint', 0) > 1000
    assert '/clock' not in counts
    assert counts['/mr_arm/sensors'] > 0.5 * 1000 * 5.0


def test_replay_with_the_calibration_reproduces_the_controllers_estimate(run, tmp_path):
    """`mr_arm replay BAG --calibration FILE` re-runs eq. 6 with the curves and Hall zeros the
    controller ran with: it equals the estimate the controller recorded."""
    from mr_actuator_ros.tools import replay
    out, s, _ = run
    rep_path = tmp_path / 'replay.json'
    assert replay.main([str(out / 'bag'), '--calibration', str(out / 'calibration.yaml'),
                        '--json', str(rep_path)]) == 0
    rep = json.loads(rep_path.read_text())
    for c in CLUTCHES:
        assert rep['clutches'][c]['vs_recorded_estimate_rmse_nm'] < 1e-6, rep['clutches'][c]
    plain = tmp_path / 'plain.json'
    assert replay.main([str(out / 'bag'), '--json', str(plain)]) == 0
    assert (json.loads(plain.read_text())['clutches']['joint1_pos']['vs_recorded_estimate_rmse_nm']
            > 1e-3)


def test_the_bag_says_which_calibration_ran(run, capsys):
    """The run's bag names the calibration (file, SHA-256, fit residual per clutch): from
    custom_data, and the same from the controller's recorded /diagnostics alone (a recording
    by hand carries no custom_data); `mr_arm analyze` prints it."""
    from mr_actuator_ros.analysis.bag_loading import load_bag
    from mr_actuator_ros.control.calibration import file_sha256
    from mr_actuator_ros.tools import analyze
    out, s, cal = run
    path = (out / 'calibration.yaml').resolve()
    data = load_bag(out / 'bag')
    c = data.calibration
    assert c['source'] == 'file' and c['file'] == str(path) and c['sha256'] == file_sha256(path)
    for name, cc in cal.clutches.items():
        assert c['fit_residual_nm'][name] == pytest.approx(cc.figures['fit_residual_nm'],
                                                           rel=1e-12)
    for key in [k for k in data.custom_data if k.startswith('calibration')]:
        del data.custom_data[key]
    d = data.calibration
    assert d['source'] == 'file' and d['file'] == str(path) and d['sha256'] == c['sha256']
    for name, cc in cal.clutches.items():      # /diagnostics carries 6 significant digits
        assert d['fit_residual_nm'][name] == pytest.approx(cc.figures['fit_residual_nm'], rel=1e-5)
    assert analyze.main([str(out / 'bag'), '--out', str(out / 'cal_analysis'), '--no-plots']) == 0
    printed = capsys.readouterr().out
    assert (f'calibration: {path} (sha256 {c["sha256"][:12]}' in printed and
            'uncalibrated' not in printed)


def test_every_status_lands_in_one_aggregator_group(run):
    """config/diagnostic_aggregator.yaml against the statuses all four nodes published in the
    run (its bag's /diagnostics): each name matches exactly one analyzer, and each analyzer's
    ``expected`` names were published."""
    out, _, _ = run
    names = set()
    with AnyReader([out / 'bag'], default_typestore=TS) as ar:
        conns = [c for c in ar.connections if c.topic == '/diagnostics']
        for conn, _, raw in ar.messages(connections=conns):
            names |= {st.name for st in ar.deserialize(raw, conn.msgtype).status}
    cfg = yaml.safe_load((ROOT / 'config' / 'diagnostic_aggregator.yaml').read_text())
    analyzers = cfg['analyzers']['ros__parameters']
    assert {n.split(':')[0] for n in names} == {'arm_sim', 'torque_controller',
                                                 'torque_reference', 'bag_recorder'}, names
    for name in names:
        assert len(aggregator_groups(name, analyzers)) == 1, (name,
                                                              aggregator_groups(name, analyzers))
    for key, a in analyzers.items():
        if isinstance(a, dict):
            assert set(a.get('expected', [])) <= names, (key, set(a['expected']) - names)
