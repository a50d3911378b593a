"""The nodes' parameter declarations (config/<node>.yaml, mr_actuator_ros.parameters): each one
complete, its rules enforced, and the params file and docs/parameters.md tables generated from
them."""
import math

import pytest
import yaml

from mr_actuator_ros.config import ConfigError
from mr_actuator_ros.parameters import NODES, ParameterValueError, declarations
from mr_actuator_ros.tools import params as params_tool

# issue 11: these must stay settable at run time, with effect (test_node_parameters_ros.py)
RUNTIME = {
    'torque_controller': {'mode', 'a_per_s', 'nu', 'kappa', 'kp_a_per_nm', 'ki_a_per_nm_s',
                          'kd_a_s_per_nm', 'field_timeout_s', 'setpoint_timeout_s',
                          'state_publish_divider'},
    'arm_sim': {'command_timeout_s', 'motor_speed_rad_s', 'publish_ground_truth'},
    'torque_reference': {'scenario', 'type', 'amplitude_nm', 'offset_nm', 'frequency_hz',
                         'phase_rad', 'f_min_hz', 'f_max_hz', 'n_freq', 'times_s', 'levels_nm',
                         't0_s', 't1_s', 'v0_nm', 'v1_nm', 'value_nm', 'duration_s'},
}


@pytest.mark.parametrize('node', NODES)
def test_every_declaration_is_complete(node):
    decls = declarations(node)
    assert decls
    for name, d in decls.items():
        assert len(d.description) > 15, name
        if d.type in ('integer', 'double') and name not in ('phase_rad', 't0_s', 't1_s', 'v0_nm',
                                                             'v1_nm', 'value_nm'):
            assert d.rule(), f'{node}.{name}: a number without a range'
        if d.default is not None:
            assert d.check(d.default) == d.default
    settable = {n for n, d in decls.items() if d.settable}
    assert RUNTIME.get(node, set()) <= settable, RUNTIME.get(node, set()) - settable
    # the -1 "use the other file's value" sentinels are gone: a gain has no numeric default
    for name in ('a_per_s', 'nu', 'kappa', 'kp_a_per_nm', 'ki_a_per_nm_s', 'kd_a_s_per_nm'):
        if name in decls:
            assert decls[name].default is None and 'default' in decls[name].description


def test_rules_refuse_with_the_reason():
    d = declarations('torque_controller')
    assert d['a_per_s'].check(700) == 700.0 and isinstance(d['a_per_s'].check(700), float)
    for bad in (-5.0, 0.0, math.nan, math.inf, 2.0e5):
        with pytest.raises(ParameterValueError, match=r'a_per_s: must be > 0 and <= 100000 1/s'):
            d['a_per_s'].check(bad)
    with pytest.raises(ParameterValueError, match='field_timeout_s: must be > 0'):
        d['field_timeout_s'].check(0.0)
    with pytest.raises(ParameterValueError, match='one of: adaptive, pid'):
        d['mode'].check('PID')
    with pytest.raises(ParameterValueError, match='state_publish_divider: must be >= 1'):
        d['state_publish_divider'].check(0)
    with pytest.raises(ParameterValueError, match='must be of type integer'):
        d['state_publish_divider'].check(2.5)
    with pytest.raises(ParameterValueError, match='must be of type bool'):
        d['supervisor'].check(1)
    r = declarations('torque_reference')
    assert r['times_s'].check([1, 2.5]) == [1.0, 2.5]
    with pytest.raises(ParameterValueError, match='double_array'):
        r['levels_nm'].check([0.0, math.nan])


def test_a_malformed_declaration_names_the_key(tmp_path, monkeypatch):
    monkeypatch.setenv('MR_ACTUATOR_CONFIG_DIR', str(tmp_path))
    cases = {
        'unknown keys': {'x': {'type': 'double', 'default': 1.0, 'description': 'a b c d e f',
                               'ranje': [0, 1]}},
        'type: must be one of': {'x': {'type': 'float', 'default': 1.0, 'description': 'abc'}},
        'description: missing': {'x': {'type': 'double', 'default': 1.0}},
        'x.default: x: must be >= 0': {'x': {'type': 'double', 'default': -1.0,
                                             'range': [0.0, 1.0], 'description': 'abc'}},
        'range: must be a number': {'x': {'type': 'double', 'default': 1.0, 'range': ['a', 1.0],
                                          'description': 'abc'}},
        'choices: a list, for string': {'x': {'type': 'double', 'default': 1.0, 'choices': [1.0],
                                              'description': 'abc'}},
    }
    for msg, body in cases.items():
        (tmp_path / 'arm_sim.yaml').write_text(yaml.safe_dump({'arm_sim': body}))
        with pytest.raises(ConfigError, match=msg):
            declarations('arm_sim')


def test_params_file_and_parameter_tables_match_the_declarations(capsys):
    assert params_tool.main(['--check']) == 0, capsys.readouterr().err
    data = yaml.safe_load(open(params_tool.config_path('arm_params.yaml')))
    assert set(data) == {f'/**/{n}' for n in NODES}
    for node in NODES:
        decls = declarations(node)
        given = data[f'/**/{node}']['ros__parameters']
        # every declared default is in the file; the resolved ones (gains, motor speed) are not
        assert set(given) == {n for n, d in decls.items() if d.default is not None}
        for name, value in given.items():
            assert decls[name].check(value) == decls[name].default, (node, name)

