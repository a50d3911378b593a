"""``mr_arm``: the package's command line (experiments, tuning, characterisation, bags).

Each subcommand lives in its own module with a ``main(argv)``; this file only dispatches, so
``mr_arm --help`` stays fast (no numba/matplotlib import until a command runs).
"""
from __future__ import annotations

import importlib
import sys

COMMANDS = {
    'demo': ('mr_actuator_ros.tools.demo',
             'the main job end to end: characterisation, paper table offline and over ROS, '
             'bags, analysis'),
    'characterize': ('mr_actuator_ros.tools.characterize',
                     'current sweeps of one clutch: hysteresis loops (PNG, JSON)'),
    'experiment': ('mr_actuator_ros.tools.experiment',
                   "the paper's experiments, offline (--offline) or over ROS"),
    'calibrate': ('mr_actuator_ros.tools.calibrate',
                  'the load-cell calibration before sensorless control: Hall zeros, '
                  'torque curves (YAML)'),
    'tune-pid': ('mr_actuator_ros.tools.tune_pid',
                 'search PID gains minimising torque RMSE on a scenario (batched simulator)'),
    'study': ('mr_actuator_ros.tools.study',
              'Monte Carlo of the ranking over the unvalidated plant values, PID re-tuned per '
              'draw (dask)'),
    'analyze': ('mr_actuator_ros.tools.analyze', 'RMSE comparison and plots from bags'),
    'replay': ('mr_actuator_ros.tools.replay',
               'what-if: re-run the sensorless torque estimator on a recorded bag'),
    'params': ('mr_actuator_ros.tools.params',
               "the nodes' parameters: the params file (config/arm_params.yaml), "
               "docs/parameters.md's tables"),
    'urdf': ('mr_actuator_ros.tools.urdf',
             'the URDF of the simulated arm and bench, from config/plant.yaml'),
    'layouts': ('mr_actuator_ros.tools.layouts',
                'the Foxglove and PlotJuggler layouts of layouts/, from the interface'),
    'bag': ('mr_actuator_ros.tools.bag',
            'bag utilities: `mr_arm bag repair DIR`, `mr_arm bag info DIR`'),
}


def usage() -> str:
    lines = ['usage: mr_arm COMMAND [ARGS...]', '', 'commands:']
    lines += [f'  {name:<13} {help_}' for name, (_, help_) in COMMANDS.items()]
    lines += ['', 'mr_arm COMMAND --help for the options of one command.']
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ('-h', '--help', 'help'):
        print(usage())
        return 0
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f'mr_arm: unknown command {name!r}\n\n{usage()}', file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[name][0])
    return int(module.main(rest) or 0)


if __name__ == '__main__':
    sys.exit(main())
