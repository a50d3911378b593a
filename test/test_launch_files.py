"""The launch files (launch/*.launch.xml) checked without the launch package (not installable
here): only the tags a declarative XML launch needs, every node an installed executable, every
parameter one its node declares with a value its declaration accepts (at the arguments'
defaults), every substitution bound to an argument, every argument described, and the README's
argument table the launch file's. The files are installed where `ros2 launch` looks."""
import ast
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml
from rosutil import ROOT, needs_install

from mr_actuator_ros.experiments.composition import (COMPOSED_EXE, COMPOSITIONS,
                                                     DEFAULT_COMPOSITION, ROLES, resolve)
from mr_actuator_ros.parameters import declarations

LAUNCH = Path(ROOT) / 'launch'
FILES = sorted(LAUNCH.glob('*.launch.xml'))
TAGS = {'launch', 'arg', 'node', 'param', 'set_env', 'group', 'push_ros_namespace', 'let'}
# nodes of other packages a launch file may start (behind an argument), with their parameters
FOREIGN = {'robot_state_publisher': {'robot_description', 'use_sim_time'}}
SUB = re.compile(r'\$\((\w[\w-]*)\s+([^()$]*)\)')      # an innermost substitution


def _declarations(exe: str) -> dict:
    """The parameters ``exe`` declares; arm_composed's are its two nodes', each prefixed with
    its node (``arm_sim.mode``)."""
    if exe == COMPOSED_EXE:
        return {f'{role}.{n}': d for role in ROLES for n, d in declarations(role).items()}
    return declarations(exe)


def _executables() -> set:
    text = (Path(ROOT) / 'setup.py').read_text()
    return set(re.findall(r"'(\w+) = mr_actuator_ros\.", text))


def _resolve(text: str, env: dict) -> str | None:
    """$(var X) from the arguments' defaults and lets, $(eval E) of literals; None where any
    other substitution (find-pkg-share, env) remains: that value is the launch system's."""
    for _ in range(20):
        m = SUB.search(text)
        if m is None:
            return text
        kind, body = m.group(1), m.group(2).strip()
        if kind == 'var':
            value = env[body]
        elif kind == 'eval':
            value = str(eval(ast.literal_eval(body), {'__builtins__': {}}))  # noqa: S307
        else:
            return None
        text = text[:m.start()] + value + text[m.end():]
    return text


@pytest.mark.parametrize('path', FILES, ids=[p.name for p in FILES])
def test_launch_file_is_declarative_and_matches_the_nodes(path):
    root = ET.parse(path).getroot()
    assert root.tag == 'launch'
    tags = {el.tag for el in root.iter()}
    assert tags <= TAGS, tags - TAGS
    args = {}
    for a in root.iter('arg'):
        assert a.get('default') is not None and a.get('description'), a.attrib
        args[a.get('name')] = a.get('default')
    env = dict(args)
    for let in root.iter('let'):
        env[let.get('name')] = _resolve(let.get('value'), env)
    for el in root.iter():
        for value in el.attrib.values():
            for name in re.findall(r'\$\(var (\w+)\)', value):
                assert name in env, f'{path.name}: $(var {name}) without an <arg>/<let>'
    exes = _executables()
    nodes = list(root.iter('node'))
    assert nodes
    for node in nodes:
        if node.get('pkg') in FOREIGN:
            assert node.get('exec') == node.get('pkg') and node.get('if'), node.attrib
            assert {prm.get('name') for prm in node.iter('param')} <= FOREIGN[node.get('pkg')]
            continue
        assert node.get('pkg') == 'mr_actuator_ros' and node.get('exec') in exes, node.attrib
        decls = _declarations(node.get('exec'))
        for prm in node.iter('param'):
            if prm.get('from') is not None:
                continue
            name = prm.get('name')
            assert name in decls or name == 'use_sim_time', f'{node.get("exec")}: {name}'
            raw = _resolve(prm.get('value'), env)
            if raw is None:
                continue
            value = yaml.safe_load(raw) if raw != '' else ''
            if name == 'use_sim_time':
                assert isinstance(value, bool), raw
            else:
                decls[name].check(value)        # ParameterValueError names the rule


def test_every_argument_value_the_description_names_is_accepted():
    """The choice arguments, at each value they document, give parameters the nodes accept."""
    root = ET.parse(LAUNCH / 'arm.launch.xml').getroot()
    args = {a.get('name'): a.get('default') for a in root.iter('arg')}
    cases = [{'controller': 'pid'}, {'timing': 'realtime'}, {'record': 'true', 'bag': 'b'},
             {'plant_mode': 'free'}, {'scenario': ''}, {'scenario': '2dof_sine_5hz'},
             {'calibration': 'calibration.yaml'}, {'robot_state_publisher': 'true'},
             {'scenario': '2dof_free_swing', 'joint2_reference': 'true', 'plant_mode': 'free',
              'calibration': 'none'}]
    for case in cases:
        env = {**args, **case}
        for let in root.iter('let'):
            env[let.get('name')] = _resolve(let.get('value'), env)
        for node in root.iter('node'):
            if node.get('pkg') in FOREIGN:
                continue
            decls = _declarations(node.get('exec'))
            for prm in node.iter('param'):
                if prm.get('name') in decls:
                    raw = _resolve(prm.get('value'), env)
                    decls[prm.get('name')].check(yaml.safe_load(raw) if raw else '')


def test_the_composed_node_gets_what_the_separate_nodes_get():
    """arm.launch.xml's composition:=composed gives arm_composed each parameter it gives arm_sim
    and torque_controller at composition:=separate, prefixed with the node, but use_sim_time
    (arm_composed sets the controller's clock from arm_sim's timing); and a composition starts
    either the two nodes or arm_composed, never both."""
    root = ET.parse(LAUNCH / 'arm.launch.xml').getroot()
    nodes = {n.get('exec'): n for n in root.iter('node')}

    def params(node):
        return {p.get('name'): p.get('value') for p in node.iter('param') if p.get('name')}
    expected = {f'{role}.{k}': v for role in ROLES for k, v in params(nodes[role]).items()
                if k != 'use_sim_time'}
    assert params(nodes[COMPOSED_EXE]) == expected
    assert all(nodes[r].get('unless') == '$(var composed)' for r in ROLES)
    assert nodes[COMPOSED_EXE].get('if') == '$(var composed)'
    assert nodes[COMPOSED_EXE].get('name') is None      # a name would rename both nodes
    froms = [p.get('from') for p in nodes[COMPOSED_EXE].iter('param') if p.get('from')]
    assert froms == ['$(var params_file)']
    # auto (the default): composed in lockstep, separate in realtime (experiments/composition.py)
    let = next(x for x in root.iter('let') if x.get('name') == 'composed').get('value')
    args = {a.get('name'): a.get('default') for a in root.iter('arg')}
    assert args['composition'] == DEFAULT_COMPOSITION
    for composition in ('auto', *COMPOSITIONS):
        for timing in ('lockstep', 'realtime'):
            env = {**args, 'composition': composition, 'timing': timing}
            assert _resolve(let, env) == str(resolve(composition, timing) == 'composed'), \
                (composition, timing)


def test_readme_argument_table_is_the_launch_files():
    from _markdown import table
    rows = table((Path(ROOT) / 'README.md').read_text(), ['argument', 'default', 'meaning'])
    printed = {r['argument'].strip('`'): (r['default'][1:-1], r['meaning']) for r in rows}
    root = ET.parse(LAUNCH / 'arm.launch.xml').getroot()
    for a in root.iter('arg'):
        assert a.get('name') in printed, a.get('name')
        default, desc = printed[a.get('name')]
        assert default == a.get('default').replace('$(find-pkg-share mr_actuator_ros)',
                                                   '<share>'), (a.get('name'), default)
        assert desc == a.get('description'), a.get('name')
    assert len(printed) == len(list(root.iter('arg')))


@pytest.mark.ros
@needs_install
def test_installed_where_ros2_tools_look():
    """launch/, config/, layouts/ and urdf/ in share/ (`make test` only: the oldest environment
    has no colcon build)."""
    from ament_index_python.packages import get_package_share_directory
    share = Path(get_package_share_directory('mr_actuator_ros'))
    for f in FILES:
        installed = share / 'launch' / f.name
        assert installed.exists() and installed.read_text() == f.read_text(), installed
    assert (share / 'config' / 'arm_params.yaml').exists()
    for shipped in [*(Path(ROOT) / 'layouts').iterdir(), *(Path(ROOT) / 'urdf').iterdir()]:
        installed = share / shipped.parent.name / shipped.name
        assert installed.read_text() == shipped.read_text(), installed


@pytest.mark.parametrize('rsp, publishes', [('false', True), ('true', False), ('True', False),
                                           ('1', False), ('0', True)])
def test_one_robot_description_publisher(rsp, publishes):
    """robot_state_publisher:=true starts it on the shipped URDF and arm_sim stops publishing
    robot_description; false leaves it to arm_sim (two latched publishers would race)."""
    root = ET.parse(LAUNCH / 'arm.launch.xml').getroot()
    env = {a.get('name'): a.get('default') for a in root.iter('arg')}
    env['robot_state_publisher'] = rsp
    for let in root.iter('let'):
        env[let.get('name')] = _resolve(let.get('value'), env)
    sim = next(n for n in root.iter('node') if n.get('exec') == 'arm_sim')
    prm = next(p for p in sim.iter('param') if p.get('name') == 'publish_robot_description')
    assert yaml.safe_load(_resolve(prm.get('value'), env)) is publishes
    rsp_node = next(n for n in root.iter('node') if n.get('pkg') == 'robot_state_publisher')
    # launch's IfCondition: 'true'/'1' (any case) start it, 'false'/'0' do not
    assert _resolve(rsp_node.get('if'), env).lower() in (('true', '1') if not publishes
                                                          else ('false', '0'))
    desc = next(p for p in rsp_node.iter('param') if p.get('name') == 'robot_description')
    assert desc.get('type') == 'str'             # a URDF is not YAML: launch must not parse it
    assert 'urdf/mr_arm.urdf' in desc.get('value')


@pytest.mark.parametrize('joint2, cal', [('false', 'auto'), ('true', 'auto'), ('true', 'none'),
                                         ('True', 'none'), ('0', 'none')])
def test_joint2_reference_starts_a_second_stream_the_nodes_wait_for(joint2, cal):
    """joint2_reference:=true starts a torque_reference on joint 2 beside joint 1's, and the
    controller (every step) and arm_sim (before step 0, without a calibration first) count both
    streams."""
    root = ET.parse(LAUNCH / 'arm.launch.xml').getroot()
    env = {a.get('name'): a.get('default') for a in root.iter('arg')}
    env.update(joint2_reference=joint2, calibration=cal)
    for let in root.iter('let'):
        env[let.get('name')] = _resolve(let.get('value'), env)
    refs = [n for n in root.iter('node') if n.get('exec') == 'torque_reference']
    started = [n for n in refs if (_resolve(n.get('if', 'True'), env) == 'True'
                                   and _resolve(n.get('unless', 'False'), env) == 'False')]
    joints = [next(p.get('value') for p in n.iter('param') if p.get('name') == 'joint')
              for n in started]
    assert joints == (['joint1', 'joint2'] if joint2 in ('true', 'True') else ['joint1'])
    assert len({n.get('name') for n in refs}) == len(refs)        # distinct node names

    def param(exe, name):
        node = next(n for n in root.iter('node') if n.get('exec') == exe)
        return int(_resolve(next(p for p in node.iter('param')
                                 if p.get('name') == name).get('value'), env))
    assert param('torque_controller', 'await_setpoint_streams') == len(joints)
    assert param('arm_sim', 'wait_for_setpoint_streams') == (0 if cal == 'auto' else len(joints))
    assert param('arm_sim', 'wait_for_clock_subscribers') == 1 + len(joints)
