"""numba is a soft dependency (mr_actuator_ros/jit.py): without it the plant and the controllers
run the same kernels as plain Python, give the same result, and say once what is missing."""
import json
import subprocess
import sys

from rosutil import ROOT

from mr_actuator_ros.experiments.offline import run_closed_loop

RUN = r'''
import json, sys
sys.modules['numba'] = None               # as on a machine without numba
from mr_actuator_ros.experiments.offline import run_closed_loop
s = run_closed_loop('2dof_sine_5hz', 'adaptive', duration_s=4.5).summary()
print(json.dumps({'rmse_nm': s['rmse_nm'], 'rmse_true_nm': s['rmse_true_nm']}))
'''


def test_the_core_runs_without_numba_and_says_so():
    with_numba = run_closed_loop('2dof_sine_5hz', 'adaptive', duration_s=4.5).summary()
    r = subprocess.run([sys.executable, '-c', RUN], capture_output=True, text=True, timeout=600,
                       cwd=ROOT, env={**__import__('os').environ, 'PYTHONPATH': ROOT})
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    # the same kernels: equal up to fastmath's reassociation in the compiled ones
    assert abs(out['rmse_nm'] - with_numba['rmse_nm']) < 1e-6 * max(1.0, with_numba['rmse_nm'])
    assert abs(out['rmse_true_nm'] - with_numba['rmse_true_nm']) < 1e-6
    assert r.stderr.count('numba is not importable') == 1, r.stderr
    assert 'slower' in r.stderr and 'install numba' in r.stderr.lower()
