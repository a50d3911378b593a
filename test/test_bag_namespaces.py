"""A bag of an arm launched in a namespace (``<push_ros_namespace namespace="arm2"/>``: its bag
holds /arm2/joint_states, /arm2/mr_arm/sensors, ...) analyses and replays as the root arm's bag
does; a bag of two arms analyses each one, or the one named, and refuses to guess for one arm.

The bags are written here by an independent writer (rosbags) from the committed lockstep bag of
test_bag_layouts.py, each message under the namespace's topic name, so every figure must equal the
root bag's to the last digit. (test_namespaces_ros.py records two namespaced arms over ROS.)"""
import json
from pathlib import Path

import pytest
import yaml
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from mr_actuator_ros.analysis.bag_analysis import analyze_bag
from mr_actuator_ros.analysis.bag_loading import AnalysisError, arm_namespaces, load_bag
from mr_actuator_ros.tools import analyze, replay

ROOT_BAG = Path(__file__).parent / 'data' / 'bag_combined_layout'


def _rewrite(out: Path, namespaces) -> Path:
    """ROOT_BAG with every topic under each of ``namespaces`` ('' keeps the root's)."""
    custom = yaml.safe_load((ROOT_BAG / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']['custom_data']
    with Reader(ROOT_BAG) as r:
        w = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP)
        w.open()
        for k, v in custom.items():
            w.set_custom_data(k, v)
        conns = {}
        for c in r.connections:
            for ns in namespaces:
                conns[c.id, ns] = w.add_connection(
                    ns + c.topic, c.msgtype, msgdef=c.msgdef.data, rihs01=c.digest,
                    offered_qos_profiles=c.ext.offered_qos_profiles)
        for c, t, data in r.messages():
            for ns in namespaces:
                w.write(conns[c.id, ns], t, data)
        w.close()
    return out


@pytest.fixture(scope='module')
def bags(tmp_path_factory):
    d = tmp_path_factory.mktemp('ns')
    return {'one': _rewrite(d / 'arm2', ['/arm2']),
            'two': _rewrite(d / 'two_arms', ['/arm1', '/arm2'])}


def _figures(a) -> dict:
    j = a.to_json()
    return {'joints': j['joints'], 'clutches': j['clutches'], 'run_ok': j['flags']['run_ok']}


def test_a_namespaced_arm_analyses_as_the_root_arm(bags):
    root = analyze_bag(ROOT_BAG)
    arm2 = analyze_bag(bags['one'])
    assert arm_namespaces(load_bag(bags['one']).topic_counts) == ['/arm2']
    assert arm2.data.namespace == '/arm2' and root.data.namespace == ''
    assert _figures(arm2) == _figures(root)
    assert arm2.to_json()['joints']['joint1']['rmse_nm'] == 0.3611458627620248
    assert arm2.scenario == '2dof_sine_5hz' and arm2.controller == 'adaptive'
    assert arm2.data.controller_diagnostics, 'its /arm2/diagnostics read'
    # named explicitly, with or without the leading slash
    assert _figures(analyze_bag(bags['one'], namespace='arm2')) == _figures(root)
    with pytest.raises(AnalysisError,
                       match=r"no arm in namespace '/arm1' \(the bag holds: '/arm2'\)"):
        load_bag(bags['one'], '/arm1')


def test_a_two_arm_bag_analyses_each_arm_or_the_one_named(bags, tmp_path, capsys):
    with pytest.raises(AnalysisError, match=r"2 arms, in namespaces '/arm1', '/arm2': name one"):
        load_bag(bags['two'])
    root = _figures(analyze_bag(ROOT_BAG))
    assert analyze.main([str(bags['two']), '--out', str(tmp_path / 'a'), '--no-plots']) == 0
    out = capsys.readouterr().out
    assert '(arm /arm1)' in out and '(arm /arm2)' in out
    res = json.loads((tmp_path / 'a' / 'analysis.json').read_text())['bags']
    assert [r['namespace'] for r in res] == ['/arm1', '/arm2']
    for r in res:
        assert {'joints': r['joints'], 'clutches': r['clutches'],
                'run_ok': r['flags']['run_ok']} == root
    assert analyze.main([str(bags['two']), '--out', str(tmp_path / 'b'), '--no-plots',
                         '--namespace', '/arm2']) == 0
    res = json.loads((tmp_path / 'b' / 'analysis.json').read_text())['bags']
    assert [r['namespace'] for r in res] == ['/arm2']
    # a namespace the bag lacks: exit 2, the message names the bag once and the choices
    assert analyze.main([str(bags['two']), '--out', str(tmp_path / 'c'), '--namespace',
                         'arm3']) == 2
    err = capsys.readouterr().err
    assert err.count(str(bags['two'])) == 1 and "'/arm1', '/arm2'" in err, err


def test_replay_takes_the_namespace(bags, tmp_path):
    assert replay.main([str(ROOT_BAG), '--json', str(tmp_path / 'root.json')]) == 0
    assert replay.main([str(bags['two']), '--json', str(tmp_path / 'none.json')]) == 2
    assert replay.main([str(bags['two']), '--namespace', '/arm1',
                        '--json', str(tmp_path / 'arm1.json')]) == 0
    root, arm1 = (json.loads((tmp_path / f'{n}.json').read_text()) for n in ('root', 'arm1'))
    assert arm1['namespace'] == '/arm1' and root['namespace'] == ''
    assert arm1['clutches'] == root['clutches'] and arm1['joints'] == root['joints']
