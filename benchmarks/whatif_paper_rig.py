"""What-ifs beside the paper_rig profile (docs/results.md): the calibrated 2-DOF rows with the
PID re-tuned (from the shipped gains) on paper_rig and on paper_rig with the held outputs' mode
more damped and/or the load cells stiffer. Prints figures; not a fit, not a test.

    python benchmarks/whatif_paper_rig.py
"""
from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))

from mr_actuator_ros.control import load_pid_gains  # noqa: E402
from mr_actuator_ros.experiments.calibrate import calibrate  # noqa: E402
from mr_actuator_ros.experiments.offline import run_closed_loop  # noqa: E402
from mr_actuator_ros.experiments.tuning import tune_pid  # noqa: E402
from mr_actuator_ros.model import load_plant_params  # noqa: E402
from mr_actuator_ros.model.profiles import (apply_plant_profile, load_plant_profile,  # noqa: E402
                                            with_mount)
from mr_actuator_ros.scenarios import get_scenario  # noqa: E402


def main() -> int:
    rig = apply_plant_profile(load_plant_params(), load_plant_profile('paper_rig'))
    cases = (('paper_rig', rig),
             ('damping ratio 0.2', with_mount(rig, damping_ratio=0.2, plants=('arm',))),
             ('load cells x4', with_mount(rig, stiffness_factor=4.0, plants=('arm',))),
             ('damping 0.2, x4', with_mount(rig, stiffness_factor=4.0, damping_ratio=0.2,
                                            plants=('arm',))))
    for label, pp in cases:
        cal = calibrate('arm', seed=0, plant_params=pp)
        row = [f'{label:<18}']
        for name in ('2dof_sine_1hz', '2dof_sine_5hz'):
            sc = get_scenario(name)
            t = tune_pid(sc, seed=0, plant_params=pp, calibration=cal, log=lambda *_: None,
                         start=load_pid_gains(name))
            run = {'plant_params': pp, 'calibration': cal, 'record_params': False}
            p = run_closed_loop(sc, 'pid', pid_gains=t.best, **run).rmse_nm()[0]
            a = run_closed_loop(sc, 'adaptive', **run).rmse_nm()[0]
            row.append(f'{name}: adaptive {a:.4f} PID {p:.4f} ratio {a / p:.2f} '
                       f'(kp {t.best.kp_a_per_nm:.3g} ki {t.best.ki_a_per_nm_s:.3g} '
                       f'kd {t.best.kd_a_s_per_nm:.3g})')
        print(' | '.join(row), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
