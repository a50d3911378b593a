"""Bag analysis (mr_arm analyze / replay) on synthetic bags written by ``rosbags`` (independent of
our recorder), with known signals.

Alignment rule (the one mr_actuator_ros.analysis.alignment documents), redone here by hand:
all times are bag log times (ns); t0 = first torque-setpoint log time (either joint); desired at a
/joint_states sample = the setpoints linearly interpolated at the sample's time; window = samples
with t0 + round(settle_s*1e9) <= t <= last setpoint log time of that joint; error = desired - load
cell.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer

from bagutil import TS

from mr_actuator_ros.model import CLUTCHES, load_plant_params
from mr_actuator_ros.tools import analyze, replay

T = TS.types
RATE_HZ = 200.0                      # joint_states / field / truth rate (chosen: small bags)
SP_RATE_HZ = 250.0                   # setpoint rate, deliberately different (ZOH exercised)
DURATION_S = 6.0                     # > settle_s = 4 s of 2dof_sine_1hz
T0_NS = 1_700_000_000_000_000_000
ALPHA = (0.0, 20.0, 5.0)             # synthetic H_lambda(B) of eq. 10, T/s per T^i
THETA = 15.0                         # synthetic theta of eq. 6, T/(A*s)
MOTOR_W = 30.0                       # rad/s
STATE_NAMES = ['torque_desired', 'torque_estimate', 'error', 'current_command', 'v_hat',
               'alpha_0', 'alpha_1', 'alpha_2']
EST_OFFSET_NM = 0.1                  # adaptive bag: controller estimate = truth + this


def _stamp(t_ns):
    return T['builtin_interfaces/msg/Time'](sec=int(t_ns // 10**9), nanosec=int(t_ns % 10**9))


def _header(t_ns, frame=''):
    return T['std_msgs/msg/Header'](stamp=_stamp(t_ns), frame_id=frame)


def _js(t_ns, names, pos, vel, eff):
    return T['sensor_msgs/msg/JointState'](header=_header(t_ns), name=list(names),
                                          position=np.asarray(pos, float),
                                          velocity=np.asarray(vel, float),
                                          effort=np.asarray(eff, float))


def _signals():
    """Known signals: field from eq. 6's dB/dt = -H(B) + theta*i (RK4), slip, eq. 6 torques."""
    plant = load_plant_params()
    cl = plant.arm.clutches
    n = int(DURATION_S * RATE_HZ)
    dt = 1.0 / RATE_HZ
    t = np.arange(n) * dt
    def cur(ts):
        return np.array([1.0 + 0.5 * np.sin(2 * np.pi * ts), 1.0 - 0.5 * np.sin(2 * np.pi * ts),
                         0.8 + 0.2 * np.sin(2 * np.pi * 0.7 * ts)])

    def f(b, c):
        return -(ALPHA[0] + ALPHA[1] * b + ALPHA[2] * b * b) + THETA * c

    i = cur(t).T.copy()
    b = np.zeros((n, 3))
    bk = np.full(3, 0.6)
    sub = 10
    h = dt / sub
    for k in range(n):      # the command i[k] is held until the next sample (as on the arm)
        b[k] = bk
        for _ in range(sub):
            k1 = f(bk, i[k])
            k2 = f(bk + h / 2 * k1, i[k])
            k3 = f(bk + h / 2 * k2, i[k])
            k4 = f(bk + h * k3, i[k])
            bk = bk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    qd = np.stack([0.5 * np.cos(2 * np.pi * t), 0.2 * np.sin(2 * np.pi * 0.5 * t)], axis=1)
    slip = np.stack([MOTOR_W - qd[:, 0], MOTOR_W + qd[:, 0], MOTOR_W - qd[:, 1]], axis=1)
    tau = np.stack([cl[k].fluid_datasheet.tau_y(b[:, k]) for k in range(3)], axis=1)
    p1 = np.array([c.p1_m3 for c in cl])
    p2 = np.array([c.p2_nm_s for c in cl])
    torque = p1 * tau + p2 * slip                                   # eq. 6, datasheet curve
    lc = np.stack([torque[:, 0] - torque[:, 1], torque[:, 2] - plant.arm.spring_torque_nm], 1)
    rng = np.random.default_rng(1)
    js_ns = T0_NS + (t * 1e9).astype(np.int64) + rng.integers(0, 200_000, n)
    m = int(DURATION_S * SP_RATE_HZ) + 2     # the reference outlasts the last sample
    sp_t = np.arange(m) / SP_RATE_HZ
    sp_ns = T0_NS - 2_000_000 + (sp_t * 1e9).astype(np.int64) + rng.integers(0, 300_000, m)
    sp = np.stack([2.0 * np.sin(2 * np.pi * sp_t), 0.5 + 0.0 * sp_t], axis=1)
    true_j = lc + 0.05 * rng.standard_normal(lc.shape)
    return dict(t=t, i=i, b=b, qd=qd, torque=torque, lc=lc, true_j=true_j, js_ns=js_ns,
                sp_ns=sp_ns, sp=sp, p1=p1, tau=tau)


SIG = None


def signals():
    global SIG
    if SIG is None:
        SIG = _signals()
    return SIG


def write_bag(path: Path, controller: str | None, scenario: str | None = '2dof_sine_1hz',
              storage=StoragePlugin.MCAP, diag_mode: str | None = None) -> Path:
    s = signals()
    f64, mf = T['std_msgs/msg/Float64'], T['sensor_msgs/msg/MagneticField']
    vec = T['geometry_msgs/msg/Vector3']
    with Writer(path, version=9, storage_plugin=storage) as w:
        if scenario:
            w.set_custom_data('scenario', scenario)
        if controller:
            w.set_custom_data('controller', controller)
        msgs = []   # (t_ns, connection, message)
        con = {}

        def conn(topic, typ):
            if topic not in con:
                con[topic] = w.add_connection(topic, typ, typestore=TS)
            return con[topic]

        for j, joint in enumerate(('joint1', 'joint2')):
            c = conn(f'/mr_arm/{joint}/torque_setpoint', 'std_msgs/msg/Float64')
            msgs += [(int(tn), c, f64(data=float(v))) for tn, v in zip(s['sp_ns'], s['sp'][:, j])]
        cjs = conn('/joint_states', 'sensor_msgs/msg/JointState')
        ctr = conn('/mr_arm/ground_truth/effort', 'sensor_msgs/msg/JointState')
        truth_names = ['joint1', 'joint2'] + [f'{c}_clutch' for c in CLUTCHES]
        for k, tn in enumerate(s['js_ns']):
            tn = int(tn)
            msgs.append((tn, cjs, _js(tn, ['joint1', 'joint2', 'motor'], [0.0, 0.0, 0.0],
                                      [s['qd'][k, 0], s['qd'][k, 1], MOTOR_W],
                                      [s['lc'][k, 0], s['lc'][k, 1], math.nan])))
            msgs.append((tn + 100, ctr, _js(tn, truth_names, [], [],
                                            list(s['true_j'][k]) + list(s['torque'][k]))))
            for ci, c in enumerate(CLUTCHES):
                msgs.append((tn - 1000, conn(f'/mr_arm/clutch/{c}/field',
                                             'sensor_msgs/msg/MagneticField'),
                             mf(header=_header(tn), magnetic_field=vec(x=0.0, y=0.0,
                                                                       z=float(s['b'][k, ci])),
                                magnetic_field_covariance=np.zeros(9))))
                msgs.append((tn + 500, conn(f'/mr_arm/clutch/{c}/current_command',
                                            'std_msgs/msg/Float64'),
                             f64(data=float(s['i'][k, ci]))))
                if k % 2 == 0:
                    est = s['torque'][k, ci] + EST_OFFSET_NM if controller != 'pid' else math.nan
                    vals = [0.0, est, 0.0, s['i'][k, ci], 1.0 / THETA, *ALPHA]
                    msgs.append((tn + 600, conn(f'/mr_arm/clutch/{c}/controller_state',
                                                'sensor_msgs/msg/JointState'),
                                 _js(tn, STATE_NAMES, vals, [], [])))
        if diag_mode:
            kv, ds = T['diagnostic_msgs/msg/KeyValue'], T['diagnostic_msgs/msg/DiagnosticStatus']
            cd = conn('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray')
            for sec in range(int(DURATION_S)):
                tn = T0_NS + sec * 10**9 + 7
                st = [ds(level=0, name=f'torque_controller: loop {c}', message='OK',
                         hardware_id=c, values=[kv(key='mode', value=diag_mode)])
                      for c in CLUTCHES]
                msgs.append((tn, cd, T['diagnostic_msgs/msg/DiagnosticArray'](
                    header=_header(tn), status=st)))
        msgs.sort(key=lambda m: m[0])
        for tn, c, msg in msgs:
            w.write(c, tn, TS.serialize_cdr(msg, c.msgtype))
    return path


def rmse_by_hand(bag: Path, joint: str, settle_s: float, measured: str = '/joint_states') -> float:
    """The few lines: rosbags AnyReader, the alignment rule of the module docstring;
    ``measured``: the load cells (/joint_states) or the ground truth's joint torques."""
    topics = {measured: [], '/mr_arm/joint1/torque_setpoint': [],
              '/mr_arm/joint2/torque_setpoint': []}
    with AnyReader([bag], default_typestore=TS) as r:
        conns = [c for c in r.connections if c.topic in topics]
        for c, t_ns, raw in r.messages(connections=conns):
            topics[c.topic].append((t_ns, r.deserialize(raw, c.msgtype)))
    sp = sorted(topics[f'/mr_arm/{joint}/torque_setpoint'], key=lambda x: x[0])
    t_sp = np.array([t for t, _ in sp])
    v_sp = np.array([m.data for _, m in sp])
    t0 = min(min(t for t, _ in topics[f'/mr_arm/{j}/torque_setpoint'])
             for j in ('joint1', 'joint2'))
    js = sorted(topics[measured], key=lambda x: x[0])
    t_js = np.array([t for t, _ in js])
    lc = np.array([m.effort[list(m.name).index(joint)] for _, m in js])
    win = (t_js >= t_sp[0]) & (t_js >= t0 + round(settle_s * 1e9)) & (t_js <= t_sp[-1])
    desired = np.interp((t_js[win] - t_sp[0]).astype(float), (t_sp - t_sp[0]).astype(float), v_sp)
    return float(np.sqrt(np.mean((desired - lc[win]) ** 2)))


@pytest.fixture(scope='module')
def bags(tmp_path_factory):
    d = tmp_path_factory.mktemp('bags')
    return {'adaptive': write_bag(d / 'adaptive', 'adaptive'),
            'pid': write_bag(d / 'pid', 'pid'),
            'sqlite': write_bag(d / 'sqlite', 'adaptive', storage=StoragePlugin.SQLITE3),
            'bare': write_bag(d / 'bare', None, scenario=None, diag_mode='pid')}


@pytest.mark.parametrize('which', ['adaptive', 'sqlite'])
@pytest.mark.parametrize('settle_s', [0.0, 4.0])
def test_rmse_equals_rosbags_recomputation(bags, tmp_path, which, settle_s):
    out = tmp_path / 'out'
    assert analyze.main([str(bags[which]), '--out', str(out), '--settle-s', str(settle_s),
                         '--no-plots']) == 0
    res = json.loads((out / 'analysis.json').read_text())['bags'][0]
    for joint in ('joint1', 'joint2'):
        assert abs(res['joints'][joint]['rmse_nm'] - rmse_by_hand(bags[which], joint, settle_s)) \
            < 1e-9
    # rmse_true: the same rule against the ground truth's joint torques
    for joint in ('joint1', 'joint2'):
        want = rmse_by_hand(bags[which], joint, settle_s, '/mr_arm/ground_truth/effort')
        assert abs(res['joints'][joint]['rmse_true_nm'] - want) < 1e-9
    assert res['joints']['joint1']['rmse_true_nm'] != res['joints']['joint1']['rmse_nm']
    # controller estimate = truth + 0.1 N*m, exactly aligned by the ZOH rule
    for c in CLUTCHES:
        assert res['clutches'][c]['estimate_mean_error_nm'] == pytest.approx(EST_OFFSET_NM,
                                                                             abs=1e-9)
        assert res['clutches'][c]['estimate_rmse_nm'] == pytest.approx(EST_OFFSET_NM, abs=1e-9)


def test_analysis_json_keys_and_comparison_table(bags, tmp_path, capsys):
    out = tmp_path / 'out'
    assert analyze.main([str(bags['adaptive']), str(bags['pid']), '--out', str(out)]) == 0
    doc = json.loads((out / 'analysis.json').read_text())
    assert len(doc['bags']) == 2
    for r, ctrl in zip(doc['bags'], ('adaptive', 'pid')):
        assert {'path', 'scenario', 'controller', 'duration_s', 'settle_s', 'joints',
                'clutches'} <= set(r)
        assert r['scenario'] == '2dof_sine_1hz' and r['controller'] == ctrl
        assert r['settle_s'] == 4.0                         # from config/scenarios.yaml
        assert r['duration_s'] == pytest.approx(DURATION_S, abs=0.02)
        assert set(r['joints']) == {'joint1', 'joint2'}
        assert all({'rmse_nm', 'rmse_true_nm'} <= set(v) for v in r['joints'].values())
        assert set(r['clutches']) == set(CLUTCHES)
        assert all({'estimate_rmse_nm', 'estimate_mean_error_nm'} <= set(v)
                   for v in r['clutches'].values())
    assert doc['bags'][1]['clutches']['joint1_pos']['estimate_rmse_nm'] is None  # PID: NaN
    text = capsys.readouterr().out
    assert 'adaptive' in text and 'paper' in text and '0.2243' in text and '0.2776' in text
    row = [ln for ln in text.splitlines() if ln.startswith('2dof_sine_1hz')]
    assert row and '0.81' in row[0]
    rm = doc['bags'][0]['joints']['joint1']['rmse_nm']
    assert f'{rm:.4f}' in row[0]
    assert (out / '2dof_sine_1hz_joint1_tracking.png').stat().st_size > 10_000
    assert (out / '2dof_sine_1hz_adaptive_parameters.png').stat().st_size > 10_000
    assert not (out / '2dof_sine_1hz_pid_parameters.png').exists()    # the PID adapts nothing


def test_identity_fallbacks(bags, tmp_path, capsys):
    out = tmp_path / 'out'
    # no custom_data (a plain bag_recorder run): no scenario -> the whole recording, said so
    assert analyze.main([str(bags['bare']), '--out', str(out), '--no-plots']) == 0
    r = json.loads((out / 'analysis.json').read_text())['bags'][0]
    assert (r['settle_s'] == 0.0 and
            r['settle_source'].startswith('none: the bag names no scenario'))
    assert r['joints']['joint1']['rmse_nm'] == pytest.approx(
        rmse_by_hand(bags['bare'], 'joint1', 0.0), abs=1e-9)
    assert 'settle 0 s (none: the bag names no scenario' in capsys.readouterr().out
    assert analyze.main([str(bags['bare']), '--out', str(out), '--no-plots',
                         '--scenario', '2dof_sine_5hz']) == 0
    r = json.loads((out / 'analysis.json').read_text())['bags'][0]
    assert r['controller'] == 'pid'                          # from /diagnostics 'mode'
    assert r['scenario'] == '2dof_sine_5hz' and r['settle_s'] == 4.0


def test_replay_datasheet_zero_error_and_fluid_scale_bias(bags, tmp_path):
    s = signals()
    j0 = tmp_path / 'r0.json'
    assert replay.main([str(bags['adaptive']), '--json', str(j0)]) == 0
    r0 = json.loads(j0.read_text())
    for j in ('joint1', 'joint2'):
        assert r0['joints'][j]['rmse_nm'] < 1e-9
    for c in CLUTCHES:
        assert r0['clutches'][c]['rmse_nm'] < 1e-9
        # the replay reproduces the recorded controller estimate (= eq. 6 + 0.1 offset here)
        assert r0['clutches'][c]['vs_recorded_estimate_rmse_nm'] == pytest.approx(EST_OFFSET_NM,
                                                                                  abs=1e-9)
    j1 = tmp_path / 'r1.json'
    assert replay.main([str(bags['adaptive']), '--fluid-scale', '1.05', '--json', str(j1)]) == 0
    r1 = json.loads(j1.read_text())
    # joint 2: estimate - load cell = 0.05 * p1 * tau_y(B_j2) exactly
    expect = 0.05 * np.mean(s['p1'][2] * s['tau'][:, 2])
    assert r1['joints']['joint2']['bias_nm'] == pytest.approx(expect, rel=1e-9)
    # per clutch: ~5 % of the torque (the viscous p2*w part is not scaled)
    for k, c in enumerate(CLUTCHES):
        share = np.mean(s['p1'][k] * s['tau'][:, k]) / np.mean(s['torque'][:, k])
        assert r1['clutches'][c]['rel_bias'] == pytest.approx(0.05 * share, rel=1e-9)
        assert 0.04 < r1['clutches'][c]['rel_bias'] <= 0.05
    assert r1['joints']['joint1']['gain'] == pytest.approx(1.05, abs=0.01)


def test_replay_polynomial_refit(bags, tmp_path):
    fits = {}
    for base in ('uniform', 'log'):
        j = tmp_path / f'p_{base}.json'
        assert replay.main([str(bags['adaptive']), '--degree', '2', '--smooth-s', '0',
                            '--time-base', base, '--json', str(j)]) == 0
        fits[base] = json.loads(j.read_text())['polynomial']
    for c in CLUTCHES:
        p = fits['uniform'][c]
        # the synthetic field obeys dB/dt = -H(B) + theta*i (degree-2 H) at uniform 200 Hz
        # samples: recovered up to the central difference's O(dt^2) error
        assert p['theta_t_per_a_s'] == pytest.approx(THETA, rel=0.02)
        assert p['alpha'][1] == pytest.approx(ALPHA[1], rel=0.02)
        assert p['residual_rms_t_s'] < 0.01 * p['dbdt_rms_t_s']
        assert p['controller_final']['v_hat_a_s_t'] == pytest.approx(1.0 / THETA)
        # on the jittered log times the residual grows (the documented limit)
        assert fits['log'][c]['residual_rms_t_s'] > p['residual_rms_t_s']


def test_replay_refuses_bad_scale(bags):
    assert replay.main([str(bags['adaptive']), '--fluid-scale', '-1']) == 2


def test_decoding_in_segments_changes_nothing(bags, monkeypatch):
    """The loader decodes into columns every FLUSH_MESSAGES messages: a small segment size
    (segments merged, names united) gives the same analysis as one segment."""
    from mr_actuator_ros.analysis import bag_analysis, bag_loading
    for which in ('adaptive', 'pid'):
        whole = bag_analysis.analyze_bag(bags[which]).to_json()
        monkeypatch.setattr(bag_loading, 'FLUSH_MESSAGES', 37)
        pieces = bag_analysis.analyze_bag(bags[which]).to_json()
        monkeypatch.undo()
        assert pieces == whole


def test_outputs_default_next_to_the_bag(bags, tmp_path):
    """One convention for both verbs: ``--out DIR`` optional, by default ``<BAG>_analysis`` /
    ``<BAG>_replay`` beside the bag, and the JSON is written there."""
    import shutil
    bag = tmp_path / 'run1'
    shutil.copytree(bags['adaptive'], bag)
    assert analyze.main([str(bag), '--no-plots']) == 0
    a = json.loads((tmp_path / 'run1_analysis' / 'analysis.json').read_text())
    assert a['bags'][0]['joints']['joint1']['rmse_nm'] > 0
    assert replay.main([str(bag)]) == 0
    r = json.loads((tmp_path / 'run1_replay' / 'replay.json').read_text())
    assert r['path'] == str(bag) and r['joints']
    assert replay.main([str(bag), '--out', str(tmp_path / 'elsewhere')]) == 0
    assert (tmp_path / 'elsewhere' / 'replay.json').exists()
    mcap = next(bag.glob('*.mcap'))                  # a single-file bag: beside its file
    assert analyze.main([str(mcap), '--no-plots']) == 0
    assert (bag / (mcap.stem + '_analysis') / 'analysis.json').exists()


def test_analyze_refuses_what_is_not_a_usable_bag(tmp_path, capsys):
    """Exit 2 with the reason on stderr, and no analysis written: a path that does not exist, a
    bag whose metadata.yaml is malformed, and a bag that holds no messages."""
    out = tmp_path / 'out'
    assert analyze.main([str(tmp_path / 'nowhere'), '--out', str(out)]) == 2
    assert 'nowhere' in capsys.readouterr().err
    bad = tmp_path / 'bad'
    bad.mkdir()
    (bad / 'metadata.yaml').write_text('rosbag2_bagfile_information: [unclosed\n')
    assert analyze.main([str(bad), '--out', str(out)]) == 2
    assert 'bad' in capsys.readouterr().err
    empty = tmp_path / 'empty'
    with Writer(empty, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        w.add_connection('/joint_states', 'sensor_msgs/msg/JointState', typestore=TS)
    assert analyze.main([str(empty), '--out', str(out)]) == 2
    err = capsys.readouterr().err
    assert 'empty: the bag holds no messages' in err, err
    assert not (out / 'analysis.json').exists()
