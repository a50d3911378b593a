"""A/B runs of a benchmark against another checkout (``--baseline-tree DIR``), in one invocation.

The benchmark script runs again as a child per measurement, importing the package from a tree's
source (``PYTHONPATH=TREE``, the tree's ``config/``) with a numba cache of its own per tree, the
two trees alternating A B A B ...; each child prints one JSON line of {case: figure}. The medians
per case and their ratio (A / B) are printed beside each other, so that the absolute figures of
one machine at one time are compared.
"""
from __future__ import annotations

import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

TREE = Path(__file__).resolve().parent.parent      # this checkout (A)


def child_env(tree: Path) -> dict:
    """The environment of a child importing the package from ``tree``'s source."""
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(tree), env.get('PYTHONPATH', '')])
    env['MR_ACTUATOR_CONFIG_DIR'] = str(tree / 'config')
    tag = hashlib.sha1(str(tree.resolve()).encode()).hexdigest()[:10]
    env['NUMBA_CACHE_DIR'] = str(Path(tempfile.gettempdir()) / f'numba_cache_{tag}')
    return env


def run_child(script: str, args: list, tree: Path) -> dict:
    """One child run of ``script`` with ``args`` (plus ``--child``) on ``tree``: its figures."""
    out = subprocess.run([sys.executable, script, *args, '--child'], env=child_env(tree),
                         cwd=str(tree), check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def compare(script: str, args: list, baseline: Path, rounds: int, unit: str,
            higher_is_better: bool) -> dict:
    """Alternate A (this tree) and B (``baseline``) ``rounds`` times each; print every run and
    the medians with their ratio. Returns {case: (median A, median B)}."""
    runs = {'A': [], 'B': []}
    for r in range(rounds):
        for label, tree in (('A', TREE), ('B', Path(baseline).resolve())):
            fig = run_child(script, args, tree)
            runs[label].append(fig)
            print(f'  round {r + 1} {label} ({tree}): '
                  + ', '.join(f'{k} {v:.1f}' for k, v in fig.items()), flush=True)
    out = {}
    print(f'medians over {rounds} alternating rounds ({unit}; A = {TREE}, B = {baseline}):')
    for case in runs['A'][0]:
        a = statistics.median(f[case] for f in runs['A'])
        b = statistics.median(f[case] for f in runs['B'])
        gain = a / b if higher_is_better else b / a
        print(f'  {case:28s} A {a:9.1f}   B {b:9.1f}   A/B {a / b:6.3f}  ({gain:.2f}x faster)')
        out[case] = (a, b)
    return out
