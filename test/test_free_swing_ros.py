"""The free-mode scenario over ROS, as `mr_arm experiment --scenario 2dof_free_swing` runs it:
arm_sim free, one torque_reference per joint answering each sample with its impedance law's
setpoint, in lockstep. The bag's summary equals the offline run, and the recorded /joint_states
show the arm swinging. Equal to the last digit in most runs here; in 2 of about 10 (both just
after a fresh build) arm_sim's first free step came out one ulp apart from the offline plant's
with the same commands, and the free arm under an outer law carries that to ~1e-5 N*m of RMSE
over 4 s (the run is 2.5 s now): a process that compiles the free-arm kernel afresh rounds
differently from one that loads it from numba's cache (docs/measurements.md, lane groups):
hence the bounds, 10x what was seen. The bag is the layouts' demo bag: every topic, field and
index the Foxglove and PlotJuggler layouts (layouts/) name is in it, and the URDF the Foxglove
3D panel animates is recorded with it."""
import glob
import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosutil import needs_install
from urdf_parser_py.urdf import URDF

from mr_actuator_ros.analysis.bag_loading import load_bag
from mr_actuator_ros.experiments.offline import run_deployed
from mr_actuator_ros.tools import layouts
from mr_actuator_ros.tools.ros_experiment import run_over_ros

pytestmark = [pytest.mark.ros, needs_install]
# the scenario's settle window (2 s) and half a second after it, which the summary's RMSE is
# taken over (500 samples); the arm's first swing spans 1.5 rad of joint 1 within it. Lockstep
# at as fast as the loop goes: each simulated second costs 1 to 4 wall seconds here
DURATION_S = 2.5


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp('free_swing')
    return out, run_over_ros('2dof_free_swing', 'adaptive', DURATION_S, out / 'run')


def test_free_swing_over_ros_is_the_offline_run(run):
    out, s = run
    assert s['timing'] == 'lockstep' and s['lockstep']['ok'] is True, s['lockstep']
    assert s['run_ok'], s
    twin = run_deployed('2dof_free_swing', 'adaptive', 'paper', duration_s=DURATION_S)
    t = twin.summary()
    assert abs(s['rmse_nm'] - t['rmse_nm']) < 1e-4, (s['rmse_nm'], t['rmse_nm'])
    assert abs(s['rmse_true_nm'] - t['rmse_true_nm']) < 1e-4
    data = load_bag(out / 'run' / 'bag')
    assert data.sim_diagnostics['mode'] == 'free'
    js = data.joint_states
    q = js.position[:, [js.names.index('joint1'), js.names.index('joint2')]]
    k = np.round(js.t_ns * 1e-6).astype(int)          # the step of each recorded state
    np.testing.assert_allclose(q, twin.joint_position_rad[0, k, :], rtol=0, atol=1e-3)
    assert np.ptp(q[:, 0]) > 0.8                       # it swings
    for joint in ('joint1', 'joint2'):                  # each law's stream, every step
        sp = data.setpoints[joint]
        assert len(sp.value) == round(DURATION_S * 1000)


def _last_messages(bag) -> tuple[dict, dict]:
    """({topic: schema text}, {topic: its last decoded message}) of the bag's MCAP file."""
    path = glob.glob(str(bag / '*.mcap'))[0]
    schemas, last = {}, {}
    with open(path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, _, msg in reader.iter_decoded_messages():
            schemas[channel.topic] = schema.data.decode()
            last[channel.topic] = msg
    return schemas, last


def _field_in_schema(schema: str, field: str) -> bool:
    first = schema.split('\n=====', 1)[0]             # the message's own definition
    return re.search(rf'^\s*\S+\[\]\s+{field}\b', first, re.M) is not None


def test_every_path_of_the_layouts_is_in_the_bag(run):
    out, _ = run
    schemas, last = _last_messages(out / 'run' / 'bag')
    fox = json.loads((layouts.layouts_dir() / layouts.FOXGLOVE_FILE).read_text())
    nodes = list(layouts.layout_nodes(fox))
    paths = [p['value'] for node in nodes if node.get('panelType') == 'Plot'
             for p in node['config']['paths']]
    urdf_layers = [node for node in nodes if node.get('layerId') == 'foxglove.Urdf']
    assert paths and urdf_layers
    expected = {layouts.foxglove_path(t, f, n): n
                for _, _, series in layouts.plots() for _, t, f, n in series}
    for value in paths:
        topic, field, idx = re.fullmatch(r'(/[\w/]+)\.(\w+)\[(\d+)\]', value).groups()
        assert topic in last, (value, sorted(last))
        assert _field_in_schema(schemas[topic], field), (value, schemas[topic][:300])
        msg = last[topic]
        assert int(idx) < len(getattr(msg, field)), value
        assert msg.name[int(idx)] == expected[value], (value, list(msg.name))
    for layer in urdf_layers:
        assert layer['controlMode'] == 'jointStates'
        robot = URDF.from_xml_string(last[layer['topic']].data)
        movable = {j.name for j in robot.joints if j.type != 'fixed'}
        assert movable <= set(last[layer['jointStatesTopic']].name), movable
    pj = ET.parse(layouts.layouts_dir() / layouts.PLOTJUGGLER_FILE).getroot()
    curves = [c.get('name') for c in pj.iter('curve')]
    assert curves
    for curve in curves:                                # <topic>/<name>/<field>
        topic = next(t for t in last if curve.startswith(t + '/'))
        name, field = curve[len(topic) + 1:].rsplit('/', 1)
        msg = last[topic]
        assert name in msg.name and len(getattr(msg, field)) == len(msg.name), curve
