#!/usr/bin/env python3
"""Proof that the fast suite can fail (issue 33, item 6): six deliberate mutations of the package,
one per key property, each built and tested in a temporary copy of this checkout.

    python test/mutations.py [--only NAME ...] [--keep] [--no-baseline] [--first] [--list]
                             [--untracked] [--json FILE] [--domain-ids LO-HI] [--venv DIR]

Run it under ``nice -n 10`` on a shared machine. For every mutation selected (all six by default;
``--only`` takes a name, a unique prefix of one, or its number, and may be repeated) it

1. copies a snapshot of this checkout: ``git clone`` of HEAD, then the working tree's tracked
   files that differ from HEAD copied over (deleted ones deleted), so uncommitted work is
   included (``--untracked``: untracked files too); the snapshot is taken once, every run
   copies it;
2. checks that each edit's old text occurs exactly once in its file (else it stops and says so:
   the code moved on and the mutation must be updated), applies the edit and compiles the file;
3. builds the copy as the Makefile's $(BUILD_STAMP) rule does (``colcon build --paths .
   mr_actuator_interfaces`` with .venv activated and ``AMENT_PREFIX_PATH=.venv``, then the numba
   cache files ``*.nbi``/``*.nbc`` deleted), reusing this checkout's .venv (no new venv);
4. runs the mutation's test files of the fast suite in the copy, with the copy's
   install/local_setup.bash sourced: ``python -m pytest -q -p no:cacheprovider -m 'not long'
   FILES``, with ``MR_ARM_DOMAIN_IDS=191-230`` (apart from others' ROS domains);
5. reports the mutation, the files run, the test ids that failed, and the time.

A mutation is caught when at least one of its tests fails. With the baseline (the default) the
same test files are first run once on an unmutated build of the same snapshot, and a test that
fails there too does not count as a catch (the host, not the mutation, failed it). The exit code
is 0 if every mutation selected was caught, 1 if one survived (or the baseline could not judge),
2 on a usage or setup error (a stale mutation, a missing test file, a failed build).

Environment: entries of this checkout (its install/, build/) and any other install of
mr_actuator_ros or mr_actuator_interfaces are removed from AMENT_PREFIX_PATH, CMAKE_PREFIX_PATH,
COLCON_PREFIX_PATH, PYTHONPATH, LD_LIBRARY_PATH and PATH, so the copy's tests run the copy's
build whatever the caller sourced. ``--keep`` keeps the temporary directory (the copies, their
build logs and pytest logs); without it everything is removed at the end.

The tests are selected by file (their test names may change; only files that ``make test``,
``-m 'not long'``, runs). What caught each mutation, with its build and test seconds (``nice -n
10`` runs of the whole script on this 2-core machine, shared with other test runs; the test ids
are those that failed under the mutation and passed unmutated; the whole run, with its
baseline of 49 tests, 52 s build + 285 s tests, took 1213 s):

1. lockstep-late-command, mr_actuator_ros/runtime/simulator.py (build 50 s, tests 159 s)
   test/test_experiment_ros.py: test_the_calibration_over_ros_is_the_offline_one,
   test_summary_keys_and_tracking, test_the_bag_says_which_calibration_ran
2. refused-not-counted, mr_actuator_ros/nodes/common.py (build 64 s, tests 165 s)
   test/test_bad_bytes_ros.py: test_bad_bytes_are_refused_and_counted_and_the_loop_runs_on
   [realtime] and [lockstep]
3. watchdog-holds-current, mr_actuator_ros/nodes/torque_controller.py (build 52 s, tests 144 s)
   test/test_lockstep_ros.py: test_lockstep_killed_simulator_trips_the_controller_watchdog
4. supervisor-never-trips, mr_actuator_ros/control/supervisor.py (build 60 s, tests 37 s)
   test/test_supervisor.py: test_a_gain_too_high_trips_it_and_the_arm_goes_passive,
   test_estimate_and_load_cell_limits_and_rearm
5. repair-drops-last-chunk, mr_actuator_ros/bag/repair.py (build 63 s, tests 14 s)
   test/test_bag_writer.py: test_truncated_file_repaired_at_every_cut,
   test_sigkill_writer_then_repair[none] and [zstd]
6. analysis-zoh-desired, mr_actuator_ros/analysis/bag_analysis.py (build 42 s, tests 20 s)
   test/test_analysis_bag.py: test_rmse_equals_rosbags_recomputation[0.0-adaptive],
   [0.0-sqlite], [4.0-adaptive], [4.0-sqlite], test_identity_fallbacks
"""
from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ('mr_actuator_ros', 'mr_actuator_interfaces')
DOMAIN_IDS = '191-230'
# the Makefile's $(BUILD_STAMP) rule (keep in step with it)
BUILD = ('source {venv}/bin/activate && AMENT_PREFIX_PATH={venv} '
         'colcon build --paths . mr_actuator_interfaces --event-handlers console_cohesion-')
PYTEST = ('source {venv}/bin/activate && source install/local_setup.bash && '
          "exec python -m pytest -q -p no:cacheprovider -m 'not long' -rfE --tb=short "
          '-o junit_family=xunit1 --junitxml={junit} {extra}{tests}')


class SetupError(Exception):
    """The script cannot judge (stale mutation, missing test file, failed build): exit 2."""


@dataclass(frozen=True)
class Edit:
    path: str                   # relative to the checkout
    old: str                    # must occur exactly once
    new: str


@dataclass(frozen=True)
class Mutation:
    name: str
    prop: str                   # the property the suite must defend
    what: str                   # the mutation in words
    edits: tuple
    tests: tuple                # test files (fast suite) that must catch it


MUTATIONS = (
    Mutation(
        'lockstep-late-command',
        '1. lockstep over ROS = offline',
        "arm_sim's lockstep driver integrates step k with the commands of step k-1 (its answers "
        'to step k applied one step late); the offline core is untouched',
        (Edit('mr_actuator_ros/runtime/simulator.py',
              '        self.command_a[0, :] = self.barrier.commands()\n'
              '        self.core.step()\n',
              '        self.core.step()\n'
              '        self.command_a[0, :] = self.barrier.commands()\n'),),
        ('test/test_experiment_ros.py',)),
    Mutation(
        'refused-not-counted',
        '2. bad bytes refused and counted',
        "every node's raw subscription (nodes.common.RawInputs) still drops and logs a payload it "
        'cannot use, but no longer counts it (the topic is listed with 0 refused)',
        (Edit('mr_actuator_ros/nodes/common.py',
              '                self.refused[name] = self.refused.get(name, 0) + 1\n',
              '                self.refused.setdefault(name, 0)\n'),),
        ('test/test_bad_bytes_ros.py',)),
    Mutation(
        'watchdog-holds-current',
        '3. 0 A when the simulator dies',
        "torque_controller's lockstep watchdog (no samples for sim_watchdog_timeout_s) still "
        'reports ERROR but repeats the last commanded currents instead of 0 A',
        (Edit('mr_actuator_ros/nodes/torque_controller.py',
              'effort=(0.0,) * len(CLUTCHES)))',
              'effort=self.rt.loop.current_a[0].tolist()))'),),
        ('test/test_lockstep_ros.py',)),
    Mutation(
        'supervisor-never-trips',
        "4. the supervisor's trip",
        "the supervisor kernel's enabled flag inverted: an enabled supervisor never trips (the "
        'band RMS and its peaks are still computed and reported)',
        (Edit('mr_actuator_ros/control/supervisor.py',
              '        if not enabled or tripped[p]:\n',
              '        if enabled or tripped[p]:\n'),),
        ('test/test_supervisor.py',)),
    Mutation(
        'repair-drops-last-chunk',
        '5. bag crash repair',
        '`mr_arm bag repair` (repair_mcap) holds each chunk\'s messages back until the next chunk '
        'begins, so the last whole chunk before the tear is not written to the repaired file',
        (Edit('mr_actuator_ros/bag/repair.py',
              '    metadata: dict[str, dict] = {}\n    n = 0\n',
              '    metadata: dict[str, dict] = {}\n    n = 0\n'
              '    held, held_chunk = [], 0       # a chunk\'s messages, until the next begins\n'),
         Edit('mr_actuator_ros/bag/repair.py',
              '            else:\n                n += copy(rec)\n',
              '            elif isinstance(rec, Message):\n'
              '                if rep.chunks != held_chunk:     # the held one was not the last\n'
              '                    n += sum(copy(m) for m in held)\n'
              '                    held, held_chunk = [], rep.chunks\n'
              '                held.append(rec)\n'
              '            else:\n                n += copy(rec)\n')),
        ('test/test_bag_writer.py',)),
    Mutation(
        'analysis-zoh-desired',
        "6. the analysis's rule",
        'the bag analysis takes the desired torque at each load-cell sample as the zero-order '
        'hold of the setpoint stream instead of its linear interpolation',
        (Edit('mr_actuator_ros/analysis/bag_analysis.py',
              '    des, valid = interp(sp.t_ns, sp.value, js.t_ns)\n',
              '    des, valid = zoh(sp.t_ns, sp.value, js.t_ns)\n'),),
        ('test/test_analysis_bag.py',)),
)


@dataclass
class TestRun:
    tests: tuple
    rc: int = -1
    seconds: float = 0.0
    outcomes: dict = field(default_factory=dict)     # test id -> passed|failed|error|skipped
    log: str = ''

    def ids(self, *kinds) -> list:
        return sorted(t for t, o in self.outcomes.items() if o in kinds)

    def counts(self) -> str:
        n = {k: len(self.ids(k)) for k in ('passed', 'failed', 'error', 'skipped')}
        return ', '.join(f'{v} {k}' for k, v in n.items() if v) or 'no tests'


# ---------------------------------------------------------------------------- the copies
def _git(*args, cwd=REPO) -> str:
    return subprocess.run(['git', '-c', 'core.quotepath=off', *args], cwd=cwd, check=True,
                          capture_output=True, text=True).stdout


def snapshot(dest: Path, untracked: bool = False) -> dict:
    """A clone of HEAD with the working tree's tracked changes copied over (and its untracked,
    not ignored files with ``untracked``); what was taken."""
    head = _git('rev-parse', 'HEAD').strip()
    subprocess.run(['git', 'clone', '--quiet', '--no-checkout', str(REPO), str(dest)],
                   check=True)
    _git('checkout', '--quiet', '--detach', head, cwd=dest)
    changed = [p for p in _git('diff', '--name-only', '--no-renames', '-z', head).split('\0')
               if p]
    if untracked:
        changed += [p for p in _git('ls-files', '--others', '--exclude-standard',
                                    '-z').split('\0') if p]
    copied, deleted = [], []
    for rel in changed:
        src, dst = REPO / rel, dest / rel
        if src.is_symlink() or src.exists():
            dst.parent.mkdir(parents=True, exist_ok=True)
            if dst.is_symlink() or dst.exists():
                dst.unlink()
            shutil.copy2(src, dst, follow_symlinks=False)
            copied.append(rel)
        elif dst.is_symlink() or dst.exists():
            dst.unlink()
            deleted.append(rel)
    return {'head': head, 'copied': copied, 'deleted': deleted}


def check_edits(root: Path, mutation: Mutation) -> None:
    """Each edit's old text occurs exactly once (edits of one file checked in turn)."""
    texts = {}
    for e in mutation.edits:
        path = root / e.path
        if not path.is_file():
            raise SetupError(f'{mutation.name}: {e.path} does not exist (moved?): update the '
                             'mutation in test/mutations.py')
        text = texts.setdefault(e.path, path.read_text(encoding='utf-8'))
        n = text.count(e.old)
        if n != 1:
            raise SetupError(f'{mutation.name}: the text to replace occurs {n} times in {e.path} '
                             f'(expected exactly once): the code moved on; update the mutation '
                             f'in test/mutations.py. Text:\n{e.old}')
        texts[e.path] = text.replace(e.old, e.new, 1)
    for t in mutation.tests:
        if not (root / t).is_file():
            raise SetupError(f'{mutation.name}: test file {t} does not exist (renamed?): '
                             'update its tests in test/mutations.py')


def apply_edits(root: Path, mutation: Mutation) -> None:
    check_edits(root, mutation)
    for e in mutation.edits:
        path = root / e.path
        path.write_text(path.read_text(encoding='utf-8').replace(e.old, e.new, 1),
                        encoding='utf-8')
    for p in sorted({e.path for e in mutation.edits}):
        try:
            compile((root / p).read_text(encoding='utf-8'), p, 'exec')
        except SyntaxError as exc:
            raise SetupError(f'{mutation.name}: the mutated {p} does not compile: {exc}') from None


# ---------------------------------------------------------------------------- environment
def _provides_package(prefix: str) -> bool:
    idx = Path(prefix) / 'share' / 'ament_index' / 'resource_index' / 'packages'
    return any((idx / p).exists() for p in PACKAGES)


def clean_env(domain_ids: str, venv: Path) -> dict:
    """The caller's environment without this checkout's (or any other) build of the package."""
    env = dict(os.environ)

    def inside(p: str, d: Path) -> bool:
        return p == str(d) or p.startswith(str(d) + os.sep)

    for var in ('AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH', 'COLCON_PREFIX_PATH', 'PYTHONPATH',
                'LD_LIBRARY_PATH', 'PATH'):
        if var not in env:
            continue
        keep = []
        for p in env[var].split(os.pathsep):
            ap = os.path.abspath(p) if p else ''
            if not p or (inside(ap, REPO) and not inside(ap, venv)):   # install/, build/, ...
                continue
            if var in ('AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH') and _provides_package(p):
                continue
            if var == 'PYTHONPATH' and any((Path(p) / pkg).is_dir() for pkg in PACKAGES):
                continue
            keep.append(p)
        if keep:
            env[var] = os.pathsep.join(keep)
        else:
            del env[var]
    for var in list(env):
        # ros_wheels_bootstrapper's guard: each Python of the venv sets LD_LIBRARY_PATH anew
        if var.startswith(('PYTEST_', 'MR_ARM_TEST_')) or var in (
                'COLCON_CURRENT_PREFIX', 'ROS_DOMAIN_ID', '_ROS_WHEELS_BOOTSTRAP_COMPLETE'):
            del env[var]
    env['MR_ARM_DOMAIN_IDS'] = domain_ids
    return env


def _bash(cmd: str, cwd: Path, env: dict, log: Path) -> int:
    with open(log, 'ab') as out:
        out.write(f'$ {cmd}\n'.encode())
        out.flush()
        return subprocess.run(['bash', '-c', cmd], cwd=cwd, env=env, stdout=out,
                              stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL).returncode


def _tail(log: Path, n: int = 30) -> str:
    lines = log.read_text(errors='replace').splitlines()
    return '\n'.join('    ' + line for line in lines[-n:])


def build(ws: Path, venv: Path, env: dict) -> float:
    t0 = time.monotonic()
    log = ws / 'mutations-build.log'
    rc = _bash(BUILD.format(venv=shlex.quote(str(venv))), ws, env, log)
    if rc != 0:
        raise SetupError(f'{ws.name}: colcon build failed (rc {rc}), {log}:\n{_tail(log)}')
    # numba's cache=True does not see edits of functions a kernel inlines: start clean
    for top in ('install', 'mr_actuator_ros'):
        for pat in ('*.nbi', '*.nbc'):
            for f in (ws / top).rglob(pat):
                f.unlink()
    return time.monotonic() - t0


def _test_id(case: ET.Element) -> str:
    name, file, cls = case.get('name', ''), case.get('file'), case.get('classname', '')
    if not file:
        return f'{cls}::{name}' if cls else name      # a collection error
    module = file[:-3].replace('/', '.') if file.endswith('.py') else file
    rest = cls[len(module) + 1:] if cls.startswith(module + '.') else ''
    return '::'.join([file] + ([rest] if rest else []) + [name])


def parse_junit(path: Path) -> dict:
    rank = {'passed': 0, 'skipped': 1, 'failed': 2, 'error': 3}
    out = {}
    if not path.exists():
        return out
    for case in ET.parse(path).getroot().iter('testcase'):
        kinds = {c.tag for c in case}
        outcome = ('error' if 'error' in kinds else 'failed' if 'failure' in kinds
                   else 'skipped' if 'skipped' in kinds else 'passed')
        tid = _test_id(case)
        if rank[outcome] >= rank.get(out.get(tid, 'passed'), 0):
            out[tid] = outcome
    return out


def run_tests(ws: Path, venv: Path, env: dict, tests: tuple, tag: str,
              first: bool) -> TestRun:
    run = TestRun(tuple(tests))
    junit = ws / f'mutations-{tag}.xml'
    log = ws / f'mutations-{tag}-pytest.log'
    cmd = PYTEST.format(venv=shlex.quote(str(venv)), junit=shlex.quote(str(junit)),
                        extra='-x ' if first else '',
                        tests=' '.join(shlex.quote(t) for t in tests))
    t0 = time.monotonic()
    run.rc = _bash(cmd, ws, env, log)
    run.seconds = time.monotonic() - t0
    run.outcomes = parse_junit(junit)
    run.log = str(log)
    if run.rc not in (0, 1) and not run.ids('failed', 'error'):
        raise SetupError(f'{tag}: pytest ended with rc {run.rc} (no test result to judge), '
                         f'{log}:\n{_tail(log)}')
    return run


# ---------------------------------------------------------------------------- the runs
def select(names: list | None) -> list:
    if not names:
        return list(MUTATIONS)
    out = []
    for n in names:
        for part in n.split(','):
            part = part.strip()
            if part.isdigit() and 1 <= int(part) <= len(MUTATIONS):
                hit = [MUTATIONS[int(part) - 1]]
            else:
                hit = [m for m in MUTATIONS if m.name == part] or \
                      [m for m in MUTATIONS if m.name.startswith(part)]
            if len(hit) != 1:
                raise SetupError(f'--only {part!r}: matches {len(hit)} mutations; names: '
                                 + ', '.join(m.name for m in MUTATIONS))
            if hit[0] not in out:
                out.append(hit[0])
    return out


def _fmt_s(s: float) -> str:
    return f'{s:.0f}'


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--only', action='append', metavar='NAME',
                    help='a mutation (name, unique prefix or number 1-6); repeatable')
    ap.add_argument('--keep', action='store_true', help='keep the temporary copies and logs')
    ap.add_argument('--no-baseline', action='store_true',
                    help='skip the unmutated run (any failure then counts as a catch)')
    ap.add_argument('--first', action='store_true',
                    help='pytest -x: stop a mutation at its first failing test (faster; lists '
                         'only that one)')
    ap.add_argument('--untracked', action='store_true',
                    help="also copy the working tree's untracked (not ignored) files")
    ap.add_argument('--list', action='store_true', help='list the mutations and exit')
    ap.add_argument('--json', type=Path, help='also write the results to this file')
    ap.add_argument('--domain-ids', default=DOMAIN_IDS, help=f'MR_ARM_DOMAIN_IDS ({DOMAIN_IDS})')
    ap.add_argument('--venv', type=Path, default=REPO / '.venv',
                    help='the venv to build and test with (this checkout\'s .venv)')
    args = ap.parse_args(argv)
    try:
        chosen = select(args.only)
    except SetupError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    if args.list:
        for i, m in enumerate(MUTATIONS, 1):
            print(f'{i}. {m.name}  [{m.prop}]\n   {m.what}\n   in: '
                  + ', '.join(sorted({e.path for e in m.edits}))
                  + '\n   tests: ' + ' '.join(m.tests))
        return 0
    venv = args.venv.resolve()
    if not (venv / 'bin' / 'activate').is_file():
        print(f'error: {venv}: no venv (run `make venv` in {REPO})', file=sys.stderr)
        return 2
    tmp = Path(tempfile.mkdtemp(prefix='mr_arm_mutations_'))
    env = clean_env(args.domain_ids, venv)
    results, code = [], 0
    t_all = time.monotonic()
    try:
        src = tmp / 'snapshot'
        snap = snapshot(src, args.untracked)
        print(f'snapshot of {REPO} at {snap["head"][:12]}'
              + (f' + {len(snap["copied"])} changed file(s) of the working tree'
                 if snap['copied'] else '')
              + (f', {len(snap["deleted"])} deleted' if snap['deleted'] else '')
              + f' in {tmp}', flush=True)
        for m in chosen:                    # stale mutations stop the run before any build
            check_edits(src, m)
        baseline = None
        if not args.no_baseline:
            tests = tuple(dict.fromkeys(t for m in chosen for t in m.tests))
            ws = tmp / 'baseline'
            shutil.copytree(src, ws, symlinks=True)
            print('baseline (unmutated): building ...', flush=True)
            b_s = build(ws, venv, env)
            baseline = run_tests(ws, venv, env, tests, 'baseline', first=False)
            bad = baseline.ids('failed', 'error')
            print(f'baseline: {baseline.counts()} in {_fmt_s(b_s)} s build + '
                  f'{_fmt_s(baseline.seconds)} s tests'
                  + ''.join(f'\n    failed unmutated: {t}' for t in bad), flush=True)
            if not args.keep:
                shutil.rmtree(ws, ignore_errors=True)
        for i, m in enumerate(chosen, 1):
            ws = tmp / m.name
            shutil.copytree(src, ws, symlinks=True)
            apply_edits(ws, m)
            print(f'[{i}/{len(chosen)}] {m.name} ({m.prop}): building ...', flush=True)
            b_s = build(ws, venv, env)
            run = run_tests(ws, venv, env, m.tests, 'mutated', first=args.first)
            failed = run.ids('failed', 'error')
            base_bad = set(baseline.ids('failed', 'error')) if baseline else set()
            caught_by = [t for t in failed if t not in base_bad]
            also = [t for t in failed if t in base_bad]
            ran = [t for t, o in run.outcomes.items() if o != 'skipped']
            r = {'name': m.name, 'property': m.prop, 'mutation': m.what,
                 'edits': [{'path': e.path, 'old': e.old, 'new': e.new} for e in m.edits],
                 'tests': list(m.tests), 'counts': run.counts(), 'caught': bool(caught_by),
                 'caught_by': caught_by, 'failed_unmutated_too': also,
                 'build_s': round(b_s, 1), 'tests_s': round(run.seconds, 1),
                 'pytest_log': run.log}
            results.append(r)
            verdict = 'CAUGHT' if caught_by else 'SURVIVED'
            print(f'[{i}/{len(chosen)}] {m.name}: {verdict}  ({run.counts()}; '
                  f'build {_fmt_s(b_s)} s, tests {_fmt_s(run.seconds)} s)\n'
                  f'    mutation: {m.what}\n'
                  f'    in: {", ".join(sorted({e.path for e in m.edits}))}\n'
                  f'    tests run: {" ".join(m.tests)}'
                  + ''.join(f'\n    failed: {t}' for t in caught_by)
                  + ''.join(f'\n    failed (but also unmutated, not counted): {t}'
                            for t in also)
                  + ('' if ran else '\n    every test was skipped: not judged'), flush=True)
            if not caught_by:
                code = 1
            if not args.keep:
                shutil.rmtree(ws, ignore_errors=True)
    except SetupError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('interrupted', file=sys.stderr)
        return 130
    finally:
        if args.keep:
            print(f'kept: {tmp}')
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f'\n{"mutation":26} {"caught":7} {"build s":>7} {"tests s":>7}  caught by')
    for r in results:
        by = r['caught_by'] or ['-']
        print(f'{r["name"]:26} {"yes" if r["caught"] else "NO":7} {_fmt_s(r["build_s"]):>7} '
              f'{_fmt_s(r["tests_s"]):>7}  {by[0]}'
              + ''.join(f'\n{"":51}{t}' for t in by[1:]))
    total = time.monotonic() - t_all
    survived = [r['name'] for r in results if not r['caught']]
    print(f'\n{len(results) - len(survived)} of {len(results)} mutations caught in '
          f'{_fmt_s(total)} s' + (f'; SURVIVED: {", ".join(survived)}' if survived else ''))
    if args.json:
        args.json.write_text(json.dumps({'results': results, 'seconds': round(total, 1)},
                                        indent=2) + '\n')
    return code


if __name__ == '__main__':
    sys.exit(main())
