"""Plant profiles (config/plant_profiles.yaml, model/profiles.py): paper_rig adds the inferred
load-cell noise floor to both load cells, and says it is inferred; bad input refused."""
import math

import pytest

from mr_actuator_ros.config import ConfigError
from mr_actuator_ros.model import BenchPlant, load_plant_params
from mr_actuator_ros.model.profiles import (apply_plant_profile, load_plant_profile,
                                            profile_names)
from mr_actuator_ros.tools import experiment

from _noise import spread_at_rest


def test_default_is_the_shipped_plant_and_paper_rig_adds_the_inferred_floor():
    assert {'default', 'paper_rig'} <= set(profile_names())
    pp0 = load_plant_params()
    d = apply_plant_profile(pp0, load_plant_profile('default'))
    assert d.arm.load_cell == pp0.arm.load_cell and d.bench.load_cell == pp0.bench.load_cell
    rig = load_plant_profile('paper_rig')
    floor = rig['load_cell_noise_floor_nm_inferred']
    assert floor == pytest.approx(0.221)
    pp = apply_plant_profile(pp0, rig)
    for new, old in ((pp.arm.load_cell, pp0.arm.load_cell),
                     (pp.bench.load_cell, pp0.bench.load_cell)):
        assert new.noise_std_nm == pytest.approx(math.hypot(old.noise_std_nm, floor))
        assert new.stiffness_nm_rad == old.stiffness_nm_rad
    # the reading at rest spreads by it
    spread = spread_at_rest(BenchPlant(pp.bench, seed=1))
    assert spread['load_cell_nm'] == pytest.approx(pp.bench.load_cell.noise_std_nm, rel=0.06)


def test_bad_profiles_are_refused(tmp_path, capsys):
    with pytest.raises(ConfigError, match='no plant profile .*lab_b'):
        load_plant_profile('lab_b')
    p = tmp_path / 'profiles.yaml'
    p.write_text('rig:\n  description: x\n  load_cell_noise_floor_nm: 0.2\n')
    with pytest.raises(ConfigError, match='load_cell_noise_floor_nm'):
        load_plant_profile('rig', p)
    p.write_text('rig:\n  load_cell_noise_floor_nm_inferred: -0.2\n')
    with pytest.raises(ConfigError, match='load_cell_noise_floor_nm_inferred'):
        load_plant_profile('rig', p)
    assert experiment.main(['--offline', '--scenario', '2dof_sine_1hz',
                            '--plant-profile', 'paper_rig']) == 2
    assert '--plant-profile' in capsys.readouterr().err
