"""The simulated hardware (plant): amplifier, rate-dependent Jiles-Atherton magnetic circuit
(paper eq. 1-2), MR fluid (eq. 3-4), clutch torque (eq. 5), sensors, the 2-DOF arm and the
1-DOF bench. No ROS in here.

    from mr_actuator_ros.model import (CLUTCHES, JOINTS, load_plant_params, ArmPlant,
                                       BenchPlant, FluidCurve, clutch_slip)
"""
from .arm import ArmPlant
from .arm_dynamics import kinetic_energy_j
from .plant import Measurement, Truth
from .bench import BenchPlant
from .clutch import CLUTCHES, JOINTS, clutch_slip
from .fluid import FluidCurve, fluid_eval
from .params import (ArmParams, BenchParams, ClutchParams, HallParams, LoadCellParams,
                     PlantParams, load_plant_params)

__all__ = ['CLUTCHES', 'JOINTS', 'load_plant_params', 'ArmPlant', 'BenchPlant', 'FluidCurve',
           'clutch_slip', 'fluid_eval', 'Measurement', 'Truth', 'kinetic_energy_j',
           'ArmParams', 'BenchParams', 'ClutchParams', 'HallParams', 'LoadCellParams',
           'PlantParams']
