"""Benchmark: lockstep simulated time over ROS. Simulated seconds per wall second with arm_sim,
torque_controller, torque_reference and bag_recorder all running (as ``mr_arm experiment``
starts them), each node's CPU time per simulated step, and, in the same run, the floor: a bare
lockstep ping-pong of the same topics (benchmarks/lockstep_floor.py).

    python benchmarks/bench_lockstep.py [--duration 10] [--scenario 2dof_sine_5hz]
        [--controller adaptive|pid] [--json out.json] [--profile S] [--designs A,B,C,D]
        [--compositions separate,composed] [--floor-options] [--floor-only]

``--compositions separate,composed`` (issue 34): each composition's floor (``composed``: the
controller called from the simulator's step, lockstep_floor.py's ``direct``, as arm_composed's
StepLink does) and its node set (``composed``: arm_composed in place of arm_sim and
torque_controller), in one invocation; each node set as a ratio to its own floor,
and composed against separate, beside the most the floors allow once the nodes' own work per
step (benchmarks/bench_node_work.py, measured in the same run) is added to each floor's step.
``--floor-options`` adds the floors of two further options: the sim and ctl roles as two nodes of
one process over DDS (``composed_dds``), and torque_reference in that process too.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))

from bench_ros_loop import cpu_seconds  # noqa: E402
from mr_actuator_ros.experiments.processes import ProcessSet  # noqa: E402
from mr_actuator_ros.scenarios import get_scenario  # noqa: E402


# the floor's processes per composition (process key -> lockstep_floor.py role); the process
# holding the sim role comes last (it starts once the others listen)
FLOOR_ROLES = {'torque_controller': 'ctl', 'torque_reference': 'ref', 'bag_recorder': 'rec',
               'arm_sim': 'sim'}
COMPOSITION_FLOOR_ROLES = {
    'separate': FLOOR_ROLES,
    # arm_composed in lockstep: the controller called from the simulator's step (StepLink)
    'composed': {'torque_reference': 'ref', 'bag_recorder': 'rec', 'arm_composed': 'direct'},
    # the other options of issue 34: the sim and ctl roles as two nodes of one process, over
    # DDS (arm_composed before StepLink, and in realtime); torque_reference in that process too
    'composed_dds': {'torque_reference': 'ref', 'bag_recorder': 'rec', 'arm_composed': 'simctl'},
    'composed_ref': {'bag_recorder': 'rec', 'arm_composed': 'simctlref'},
}


def floor(steps: int, design: str = 'A', composition: str = 'separate') -> dict:
    """One design of benchmarks/lockstep_floor.py, its roles as processes of ``composition``:
    simulated s per wall s and each process's CPU us per step (between the sim's ``start`` and
    its end)."""
    here = os.path.dirname(os.path.abspath(__file__))
    roles = COMPOSITION_FLOOR_ROLES[composition]
    with ProcessSet(env={'PYTHONPATH': here + os.pathsep + os.environ.get('PYTHONPATH', '')},
                    log_dir=tempfile.mkdtemp(prefix='floor_')) as procs:
        for name, role in roles.items():
            procs.start(f'floor_{role}', '--role', role, '--design', design, '--steps', str(steps),
                        key=name, python_module='lockstep_floor')
        log = procs.log_dir / f'{list(roles)[-1]}.log'
        end = time.monotonic() + 90
        while time.monotonic() < end and 'start' not in log.read_text():
            time.sleep(0.01)
        cpu0 = {k: cpu_seconds(p.pid) for k, p in procs.procs.items()}
        while time.monotonic() < end and 'steps_per_s' not in log.read_text():
            time.sleep(0.01)
        cpu = {k: cpu_seconds(p.pid) - cpu0[k] for k, p in procs.procs.items()}
        text = log.read_text()
        if 'steps_per_s' not in text:
            return {'sim_s_per_wall_s': float('nan'), 'stalled': True, 'cpu_us_per_step': {}}
        fields = text.split('steps_per_s ', 1)[1].split()
        rate = float(fields[0])
        resends = int(fields[2]) if len(fields) > 2 and fields[1] == 'resends' else 0
    return {'sim_s_per_wall_s': rate * 1e-3, 'resends': resends,
            'cpu_us_per_step': {k: 1e6 * v / steps for k, v in cpu.items()}}


def node_work_us(steps: int, controller: str) -> float:
    """The two nodes' own work per step without DDS (benchmarks/bench_node_work.py, in a child):
    serial in either composition, since step k+1 waits for step k's command."""
    import subprocess
    here = os.path.dirname(os.path.abspath(__file__))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [os.path.dirname(here)] + [p for p in [os.environ.get('PYTHONPATH')] if p]))
    out = subprocess.run([sys.executable, os.path.join(here, 'bench_node_work.py'), '--child',
                          '--steps', str(steps), '--mode', controller],
                         capture_output=True, text=True, check=True, env=env).stdout
    return float(json.loads(out.strip().splitlines()[-1])['us_per_step'])


def ratio_allowed(separate_floor: float, composed_floor: float, work_us: float) -> float:
    """The most composed / separate can be when each step adds ``work_us`` of serial work to its
    floor's step (floors in simulated s per wall s: one 1 ms step takes 1000 / floor us)."""
    return (1000.0 / separate_floor + work_us) / (1000.0 / composed_floor + work_us)


def profile_steps(procs, seconds: float) -> dict:
    """py-spy profile (profile_nodes.profile) of arm_sim and torque_controller in turn: the
    share of each node's CPU by callback and kind of work (``full`` scales the shares to the
    node's CPU per simulated step of the whole run)."""
    import profile_nodes
    out = {}
    for name in [k for k in ('arm_sim', 'torque_controller', 'arm_composed')
                 if k in procs.procs]:
        r = profile_nodes.profile(procs.procs[name].pid, seconds, 500,
                                  str(procs.log_dir / f'{name}.raw'))
        total = max(r['cpu_s'], 1e-9)
        out[name] = {'other_threads': r['other_threads_s'] / total,
                     'callbacks': {k: v / total for k, v in r['callbacks'].most_common(8)},
                     'kinds': {k: v / total for k, v in r['kinds'].items()}}
    return out


def full(scenario_name: str, controller: str, duration: float, profile_s: float = 0.0,
         composition: str = 'separate') -> dict:
    from mr_actuator_ros.tools.ros_experiment import _GraphProbe, _start_lockstep, _wait
    sc = get_scenario(scenario_name)
    out = Path(tempfile.mkdtemp(prefix='bench_lockstep_'))
    with ProcessSet(log_dir=out / 'logs') as procs:
        probe = _GraphProbe(procs.domain_id, clock=True)
        try:
            _start_lockstep(procs, probe, sc, controller, duration, 0, 'none', None,
                            [f'scenario={scenario_name}'], out / 'bag', False, 0.0,
                            composition=composition)
            _wait(lambda: probe.sim_time_ns() >= 0, 120, 'step 0', procs)
            cpu0 = {k: cpu_seconds(p.pid) for k, p in procs.procs.items()}
            t0, s0 = time.monotonic(), probe.sim_time_ns()
            end_ns = (round(duration * 1000) - 1) * 1_000_000
            prof = profile_steps(procs, profile_s) if profile_s else None
            _wait(lambda: probe.sim_time_ns() >= end_ns, 30 + 20 * duration, 'the end', procs)
            wall = time.monotonic() - t0
            steps = (probe.sim_time_ns() - s0) / 1e6
            cpu = {k: cpu_seconds(p.pid) - cpu0[k] for k, p in procs.procs.items()}
        finally:
            probe.close()
    per_step = {k: 1e6 * v / steps for k, v in cpu.items()}
    for name, f in (prof or {}).items():
        us = per_step[name]
        f['cpu_us_per_step'] = us
        f['other_threads_us_per_step'] = f.pop('other_threads') * us
        f['callbacks_us_per_step'] = {k: v * us for k, v in f.pop('callbacks').items()}
        f['kinds_us_per_step'] = {k: v * us for k, v in f.pop('kinds').items()}
    return {'composition': composition, 'sim_s_per_wall_s': steps * 1e-3 / wall, 'steps': steps,
            'wall_s': wall,
            'profile': prof,
            'cpu_us_per_step': {k: 1e6 * v / steps for k, v in cpu.items()},
            'cpu_percent_of_core': {k: 100 * v / wall for k, v in cpu.items()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--duration', type=float, default=10.0, help='simulated seconds')
    ap.add_argument('--scenario', default='2dof_sine_5hz')
    ap.add_argument('--controller', default='adaptive', choices=('adaptive', 'pid'))
    ap.add_argument('--json', help='write the figures to this file')
    ap.add_argument('--profile', type=float, default=0.0, metavar='S',
                    help='also py-spy arm_sim and torque_controller (or arm_composed) for S s '
                         'each (skews the speed)')
    ap.add_argument('--designs', default='A',
                    help='floor designs of lockstep_floor.py to run first, comma-separated '
                         '(A,B,C,D,BD,CD); the first one is the ratio\'s floor')
    ap.add_argument('--compositions', default='separate',
                    help='separate,composed: each composition\'s floors, then its node set')
    ap.add_argument('--floor-options', action='store_true',
                    help='also the floors of the other options: the two nodes over DDS in '
                         'one process (composed_dds), and torque_reference with them '
                         '(composed_ref)')
    ap.add_argument('--floor-steps', type=int, default=20000)
    ap.add_argument('--floor-only', action='store_true', help='the floors only, not the nodes')
    a = ap.parse_args(argv)
    compositions = a.compositions.split(',')
    for c in compositions:
        if c not in ('separate', 'composed'):
            ap.error(f'--compositions: {c!r} is not separate or composed')
    designs = a.designs.split(',')
    r = {'date': time.strftime('%Y-%m-%d %H:%M'), 'floors': {}, 'nodes': {}}
    for c in compositions + (['composed_dds', 'composed_ref'] if a.floor_options else []):
        for d in designs:
            f = r['floors'][f'{c}:{d}'] = floor(a.floor_steps, d, c)
            print(f"floor {c} {d:<3} {f['sim_s_per_wall_s']:6.3f} x real time "
                  f"({f.get('resends', 0)} resends); CPU us per step: " +
                  ', '.join(f'{k} {v:.0f}' for k, v in f['cpu_us_per_step'].items()), flush=True)
    if not a.floor_only:
        for c in compositions:
            n = r['nodes'][c] = full(a.scenario, a.controller, a.duration,
                                     a.profile, c)
            fl = r['floors'][f'{c}:{designs[0]}']['sim_s_per_wall_s']
            n['floor_sim_s_per_wall_s'] = fl
            n['ratio_to_floor'] = n['sim_s_per_wall_s'] / fl
            print(f"lockstep, {c} ({a.scenario}, {a.controller}): {n['sim_s_per_wall_s']:.3f} x "
                  f"real time; its floor {designs[0]} (same run) {fl:.3f} x; ratio "
                  f"{n['ratio_to_floor']:.2f}", flush=True)
            for k in n['cpu_us_per_step']:
                print(f"  {k:<20} {n['cpu_us_per_step'][k]:7.0f} us CPU per step "
                      f"({n['cpu_percent_of_core'][k]:5.1f} % of a core)")
            for k, f in (n['profile'] or {}).items():
                print(f"  profile {k}: {f['cpu_us_per_step']:.0f} us per step (DDS threads "
                      f"{f['other_threads_us_per_step']:.0f}); by kind: " + ', '.join(
                          f'{m} {v:.0f}' for m, v in f['kinds_us_per_step'].items()))
                for cb, v in f['callbacks_us_per_step'].items():
                    print(f'    {v:6.0f} us  {cb}')
        if {'separate', 'composed'} <= set(r['nodes']):
            ratio = (r['nodes']['composed']['sim_s_per_wall_s']
                     / r['nodes']['separate']['sim_s_per_wall_s'])
            r['composed_vs_separate'] = ratio
            print(f'composed against separate (same run): {ratio:.2f}x (gate >= 1.8x)')
            fs = r['floors'][f'separate:{designs[0]}']['sim_s_per_wall_s']
            fc = r['floors'][f'composed:{designs[0]}']['sim_s_per_wall_s']
            w = r['node_work_us_per_step'] = node_work_us(10000, a.controller)
            r['composed_vs_separate_allowed'] = allowed = ratio_allowed(fs, fc, w)
            print(f'  the floors allow {fc / fs:.2f}x with no work; with the nodes\' own work '
                  f'({w:.0f} us per step without DDS, same run, serial in both) at most '
                  f'{allowed:.2f}x; separate at most {1000 / fs / (1000 / fs + w):.2f} of its '
                  'floor')
    if a.json:
        Path(a.json).write_text(json.dumps(r, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
