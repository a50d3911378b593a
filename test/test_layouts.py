"""The shipped layouts (layouts/) are what `mr_arm layouts` builds from the interface; that they
are installed: test_launch_files.py; that every path they name is in a recorded bag:
test_free_swing_ros.py."""
import json
import xml.etree.ElementTree as ET

import pytest

from mr_actuator_ros.tools import layouts


def test_the_shipped_layouts_are_current():
    pytest.importorskip('foxglove.layouts', reason='foxglove-sdk builds the Foxglove layout '
                        '(requirements.txt; not in the oldest environment)')
    out = layouts.layouts_dir()
    for name, text in layouts.generated().items():
        assert (out / name).read_text() == text, f'{name}: run `mr_arm layouts --write`'
    assert layouts.main(['--check']) == 0


def test_every_named_array_the_layouts_index_has_unique_names():
    """Foxglove indexes a named array; a name twice (the clutch joint2 beside the joint joint2)
    would plot the wrong entry, and the package's own readers refuse duplicate names."""
    for _, _, series in layouts.plots():
        for _, topic, _, name in series:
            names = layouts.names_of(topic)
            assert len(set(names)) == len(names) and name in names, (topic, name)


def test_both_layouts_plot_the_same_series():
    fox = json.loads((layouts.layouts_dir() / layouts.FOXGLOVE_FILE).read_text())
    values = [p['value'] for node in layouts.layout_nodes(fox)
              if node.get('panelType') == 'Plot' for p in node['config']['paths']]
    pj = ET.parse(layouts.layouts_dir() / layouts.PLOTJUGGLER_FILE).getroot()
    curves = [c.get('name') for c in pj.iter('curve')]
    expected = [(t, f, n) for _, _, series in layouts.plots() for _, t, f, n in series]
    assert values == [layouts.foxglove_path(*s) for s in expected]
    assert curves == [layouts.plotjuggler_path(*s) for s in expected]
    assert len(expected) >= 12 and {t for t, _, _ in expected} == {
        '/mr_arm/controller_state', '/joint_states', '/mr_arm/current_command', '/mr_arm/sensors'}
