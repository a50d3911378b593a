"""Check that two checkouts compute the same bits: offline runs, batched plants, the torque
loops, the PID tuner, a study chunk and lockstep node runs (not a test: a tool for changes that
must not move a number).

Each part runs in a subprocess per tree, importing the package from that tree's source
(PYTHONPATH=TREE) with a numba cache of its own, and dumps its arrays to .npz; then every array
of the one tree is compared with the other's by ``np.array_equal`` (bit-equal for finite
values; NaN equal to NaN at the same place).

    python benchmarks/check_bit_equal.py --baseline-tree /tmp/wt_base [--tree .] [--out DIR]
        [--parts offline,plant,loop,tune,study,lockstep]
"""
from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

PARTS = ('offline', 'plant', 'loop', 'tune', 'study', 'lockstep')
SCENARIOS = ('2dof_sine_1hz', '2dof_sine_5hz', '2dof_free_swing', '1dof_multisine')


def _run_arrays(prefix: str, r) -> dict:
    out = {}
    for name in ('t_s', 'desired_nm', 'desired_filtered_nm', 'measured_nm', 'true_nm',
                 'current_a', 'saturated', 'clutch_desired_nm', 'clutch_true_nm',
                 'estimate_nm', 'v_hat', 'alpha', 'joint_position_rad'):
        v = getattr(r, name)
        if v is not None:
            out[f'{prefix}.{name}'] = np.asarray(v)
    return out


def part_offline() -> dict:
    """Closed-loop runs of the scenarios, both controllers, one arm and a batch of three."""
    from mr_actuator_ros.experiments.offline import run_closed_loop
    from mr_actuator_ros.scenarios import get_scenario
    out = {}
    for sc in SCENARIOS:
        settle = get_scenario(sc).settle_s
        for ctl in ('adaptive', 'pid'):
            for n in (1, 3):
                r = run_closed_loop(sc, ctl, n=n, seed=7,
                                    duration_s=settle + (1.5 if n == 1 else 0.5))
                out.update(_run_arrays(f'{sc}.{ctl}.n{n}', r))
    return out


def _plant_series(plant, steps: int, rng) -> dict:
    rec = {k: [] for k in ('field', 'lc', 'q', 'qd', 'mpos', 'b', 'cur', 'torque', 'tauj', 'lct')}
    nc = plant.nc
    for _ in range(steps):
        plant.step(rng.uniform(-0.5, 3.0, (plant.n, nc)))
        m, t = plant.measure(), plant.truth()
        for key, v in (('field', m.field_t), ('lc', m.load_cell_nm), ('q', m.joint_pos_rad),
                       ('qd', m.joint_vel_rad_s), ('mpos', m.motor_pos_rad),
                       ('b', t.field_t), ('cur', t.coil_current_a),
                       ('torque', t.clutch_torque_nm), ('tauj', t.joint_torque_nm),
                       ('lct', t.load_cell_torque_nm)):
            rec[key].append(v)
    return {k: np.stack(v) for k, v in rec.items()}


def part_plant() -> dict:
    """Batched plants (n=256, random commands, 1500 steps) blocked and free, a plant of two
    lane groups, the bench, and the (nc,) command broadcast."""
    from mr_actuator_ros.model import ArmPlant, BenchPlant, load_plant_params
    pp = load_plant_params()
    out = {}
    for mode in ('blocked', 'free'):
        s = _plant_series(ArmPlant(pp.arm, n=256, seed=3, mode=mode), 1500,
                          np.random.default_rng(11))
        out.update({f'arm256.{mode}.{k}': v for k, v in s.items()})
        s = _plant_series(ArmPlant(pp.arm, n=1, seed=5, mode=mode), 1500,
                          np.random.default_rng(12))
        out.update({f'arm1.{mode}.{k}': v for k, v in s.items()})
    import dataclasses
    other = dataclasses.replace(pp.arm, motor_speed_rad_s=pp.arm.motor_speed_rad_s * 0.8)
    s = _plant_series(ArmPlant([pp.arm, other], n=8, seed=[1, 2], mode='free'), 400,
                      np.random.default_rng(13))
    out.update({f'groups.{k}': v for k, v in s.items()})
    s = _plant_series(BenchPlant(pp.bench, n=4, seed=4), 800, np.random.default_rng(14))
    out.update({f'bench.{k}': v for k, v in s.items()})
    p = ArmPlant(pp.arm, n=4, seed=6, mode='blocked')
    rec = []
    for k in range(200):
        p.step([1.0 + 0.001 * k, 0.5, 2.0])
        rec.append(p.measure().field_t)
    out['broadcast.field'] = np.stack(rec)
    return out


def part_loop() -> dict:
    """ArmTorqueLoop alone on random inputs, both modes, n=1 and n=5: holds on some samples,
    load cells that trip the supervisor, a reset and a re-arm."""
    from mr_actuator_ros.control import load_controller_params, load_pid_gains
    from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
    from mr_actuator_ros.model import load_plant_params
    arm = load_plant_params().arm
    ctrl = load_controller_params(None, plant='arm')
    gains = load_pid_gains('2dof_sine_1hz')
    out = {}
    for mode in ('adaptive', 'pid'):
        for n in (1, 5):
            rng = np.random.default_rng(21 + n)
            loop = ArmTorqueLoop(mode, arm, ctrl, arm.dt_s, n=n, pid_gains=gains)
            rec = {k: [] for k in ('i', 'des', 'ddes', 'cdes', 'clip', 'est', 'sat', 'trip')}
            for k in range(3000):
                sp = rng.uniform(-5, 8, (n, 2)) if k % 300 < 150 else np.full((n, 2), 2.0)
                field = rng.uniform(0.0, 0.8, (n, 3))
                slip = rng.uniform(5, 40, (n, 3))
                lc = sp + rng.normal(0, 0.3, (n, 2))
                if 1200 <= k < 1210:
                    lc = lc * 100.0                      # beyond capacity: the supervisor trips
                hold = rng.random((n, 3)) < 0.02 if k % 7 == 0 else None
                i = loop.step(sp, field, slip, lc, hold=hold)
                for key, v in (('i', i), ('des', loop.joint_des_nm),
                               ('ddes', loop.joint_des_dot_nm_s), ('cdes', loop.clutch_des_nm),
                               ('clip', loop.clipped), ('est', loop.estimate_nm),
                               ('sat', loop.saturated),
                               ('trip', loop.supervisor.tripped.copy())):
                    rec[key].append(np.array(v, copy=True))
                if k == 1500:
                    loop.rearm()
                if k == 2500:
                    loop.reset()
            out.update({f'{mode}.n{n}.{k}': np.stack(v) for k, v in rec.items()})
            out[f'{mode}.n{n}.trips'] = np.array(loop.supervisor.trips)
    return out


def part_tune() -> dict:
    """A small PID tuning (a batch of gain sets searched over rounds)."""
    from mr_actuator_ros.experiments.tuning import tune_pid
    from mr_actuator_ros.scenarios import get_scenario
    out = {}
    for sc in ('2dof_sine_1hz', '1dof_multisine'):
        r = tune_pid(sc, batch=6, rounds=2, seed=1, duration_s=get_scenario(sc).settle_s + 0.6,
                     log=lambda *a, **k: None)
        out[f'{sc}.history'] = np.array(r.history, dtype=float)
        out[f'{sc}.best'] = np.array([r.best.kp_a_per_nm, r.best.ki_a_per_nm_s,
                                      r.best.kd_a_s_per_nm, r.best_rmse_nm], dtype=float)
    return out


def part_study() -> dict:
    """A study chunk of two draws (calibrate, tune, run each), shortened."""
    import dataclasses
    import json
    from mr_actuator_ros.experiments.study import load_study_spec, run_chunk
    from mr_actuator_ros.scenarios import get_scenario
    spec = load_study_spec()
    settle = max(get_scenario(sc).settle_s for sc in spec.scenarios)
    spec = dataclasses.replace(spec, duration_s=settle + 0.6, tuning_batch=4, tuning_rounds=1)
    rows = run_chunk(spec, 5, [0, 1])
    for r in rows:
        r.pop('wall_s', None)
    text = json.dumps(rows, sort_keys=True, default=repr)
    return {'rows_json': np.frombuffer(text.encode(), dtype=np.uint8)}


def part_lockstep(steps: int = 3000) -> dict:
    """arm_sim + torque_controller in one process in lockstep (publishers captured, as
    benchmarks/bench_node_work.py), every published byte of every step: adaptive blocked, pid
    blocked, adaptive free."""
    out = {}
    for tag, args in (('adaptive.blocked', []), ('pid.blocked', ['torque_controller:mode:=pid']),
                      ('adaptive.free', ['arm_sim:mode:=free'])):
        cmd = [sys.executable, '-c', _LOCKSTEP_CHILD, str(steps), *args]
        with tempfile.TemporaryDirectory() as d:
            subprocess.run(cmd + [d], check=True)
            with np.load(Path(d) / 'ls.npz') as z:
                out.update({f'{tag}.{k}': z[k] for k in z.files})
    return out


_LOCKSTEP_CHILD = r'''
import sys
import numpy as np
import rclpy
steps, extra, outdir = int(sys.argv[1]), sys.argv[2:-1], sys.argv[-1]
args = ['--ros-args', '-p', 'timing:=lockstep', '-p', 'use_sim_time:=true', '--log-level', 'warn']
for a in extra:
    args += ['-p', a]
rclpy.init(args=args)
from mr_actuator_ros.nodes.arm_sim import ArmSim
from mr_actuator_ros.nodes.torque_controller import TorqueController
sim, ctl = ArmSim(), TorqueController()
box, log = {}, {}
def capture(name):
    def publish(raw):
        box[name] = raw
        log.setdefault(name, []).append(bytes(raw))
    return publish
for name, pub in (('sensors', sim.sensors_pub), ('truth', sim.truth_pub), ('js', sim.js_pub),
                  ('clock', sim.clock_pub), ('cmd', ctl.cmd_pub), ('state', ctl.state_pub)):
    if pub is not None:
        pub.publish = capture(name)
sim._publish_step()
for _ in range(steps):
    ctl._sensors_cb(box['sensors'])
    sim._commands_cb(box['cmd'])
np.savez(outdir + '/ls.npz', **{k: np.frombuffer(b''.join(v), dtype=np.uint8)
                                for k, v in log.items()},
         **{k + '.count': np.array(len(v)) for k, v in log.items()})
sim.destroy_node()
ctl.destroy_node()
rclpy.shutdown()
'''


def _child(part: str, out: str) -> int:
    arrays = globals()[f'part_{part}']()
    np.savez(out, **arrays)
    return 0


def _dump(tree: Path, part: str, out: Path) -> None:
    """Run ``part`` with the package imported from ``tree``'s source, into ``out``."""
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(tree), env.get('PYTHONPATH', '')])
    tag = hashlib.sha1(str(tree.resolve()).encode()).hexdigest()[:10]
    env['NUMBA_CACHE_DIR'] = str(Path(tempfile.gettempdir()) / f'numba_cache_{tag}')
    env['MR_ACTUATOR_CONFIG_DIR'] = str(tree / 'config')
    subprocess.run([sys.executable, __file__, '--child', part, '--child-out', str(out)],
                   env=env, check=True, cwd=str(tree))


def compare(a_path: Path, b_path: Path) -> tuple[int, list[str]]:
    """(arrays compared, names of those that differ or are missing on one side)."""
    bad = []
    with np.load(a_path) as a, np.load(b_path) as b:
        names = sorted(set(a.files) | set(b.files))
        for k in names:
            if k not in a.files or k not in b.files:
                bad.append(f'{k} (missing)')
                continue
            x, y = a[k], b[k]
            eq = x.shape == y.shape and (np.array_equal(x, y, equal_nan=x.dtype.kind == 'f')
                                         if x.dtype.kind in 'fc' else np.array_equal(x, y))
            if eq and x.dtype.kind == 'f':           # the sign of zero too
                eq = np.array_equal(np.signbit(x), np.signbit(y))
            if not eq:
                bad.append(k)
    return len(names), bad


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--baseline-tree', type=Path)
    ap.add_argument('--tree', type=Path, default=Path(__file__).resolve().parent.parent)
    ap.add_argument('--out', type=Path, default=Path(tempfile.gettempdir()) / 'bit_equal')
    ap.add_argument('--parts', default=','.join(PARTS))
    ap.add_argument('--child', help=argparse.SUPPRESS)
    ap.add_argument('--child-out', help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        return _child(a.child, a.child_out)
    if a.baseline_tree is None:
        ap.error('--baseline-tree is required')
    a.out.mkdir(parents=True, exist_ok=True)
    failed = 0
    for part in a.parts.split(','):
        paths = []
        for label, tree in (('base', a.baseline_tree), ('new', a.tree)):
            path = a.out / f'{part}.{label}.npz'
            _dump(tree.resolve(), part, path)
            paths.append(path)
        n, bad = compare(*paths)
        failed += bool(bad)
        print(f'{part:9s}: {n - len(bad)}/{n} arrays bit-equal'
              + (f'; DIFFER: {", ".join(bad[:12])}' if bad else ''), flush=True)
    print('ALL BIT-EQUAL' if not failed else f'{failed} part(s) differ')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
