"""numba is a soft dependency (mr_actuator_ros/jit.py): without it the plant and the controllers
run the same kernels as plain Python, give the same result, and say once what is missing."""
import json
import subprocess
import sys

import numpy as np
from rosutil import ROOT

# One simulated second of the torque_controller's loop on the offline arm (both sides run this):
# every sample's currents and load cells, so that each kernel of the plant and of the adaptive
# loop (adaptation included, from the first sample) is compared, not a summary of them. A second
# suffices: the kernels are the same at every step; pure Python takes ~4 ms a step.
LOOP = r'''
import json
import numpy as np
from mr_actuator_ros.control import load_controller_params
from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
from mr_actuator_ros.model import ArmPlant, clutch_slip, load_plant_params
from mr_actuator_ros.scenarios import get_scenario
pp, cp = load_plant_params(), load_controller_params(plant='arm')
sc = get_scenario('2dof_sine_5hz')
plant = ArmPlant(pp.arm, n=1, seed=0, mode='blocked')
loop = ArmTorqueLoop('adaptive', pp.arm, cp, pp.arm.dt_s)
sp, out = np.zeros((1, 2)), []
for k in range(1000):
    sp[0, 0] = float(sc.reference(k * pp.arm.dt_s)[0])
    m = plant.measure()
    i = loop.step(sp, m.field_t, clutch_slip(m.motor_vel_rad_s, m.joint_vel_rad_s),
                  m.load_cell_nm).copy()
    plant.step(i)
    out.append(list(i.ravel()) + list(m.load_cell_nm.ravel()))
print(json.dumps(out))
'''


def _run(without_numba: bool) -> subprocess.CompletedProcess:
    code = ("import sys\nsys.modules['numba'] = None      # as on a machine without numba\n"
            if without_numba else '') + LOOP
    return subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=600, cwd=ROOT, env={**__import__('os').environ,
                                                       'PYTHONPATH': ROOT})


def test_the_core_runs_without_numba_and_says_so():
    with_numba, without = _run(False), _run(True)
    assert with_numba.returncode == 0, with_numba.stderr[-2000:]
    assert without.returncode == 0, without.stderr[-2000:]
    a = np.array(json.loads(with_numba.stdout.strip().splitlines()[-1]))
    b = np.array(json.loads(without.stdout.strip().splitlines()[-1]))
    assert a.shape == b.shape == (1000, 5)
    assert np.abs(a[:, :3]).max() > 0.1, 'the loop drives the clutches (A)'
    # the same kernels: equal up to fastmath's reassociation in the compiled ones
    np.testing.assert_allclose(b, a, rtol=1e-6, atol=1e-9)
    assert without.stderr.count('numba is not importable') == 1, without.stderr
    assert 'slower' in without.stderr and 'install numba' in without.stderr.lower()
    assert 'numba is not importable' not in with_numba.stderr
