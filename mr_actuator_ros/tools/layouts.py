"""``mr_arm layouts [--write | --check]``: the Foxglove and PlotJuggler layouts of the arm, in
``layouts/`` (installed to share/mr_actuator_ros/layouts).

Both show the same plots: per joint the desired torque the loops track against the load cell,
the three coil currents, the three Hall fields, the adapted parameters; the Foxglove one also
animates the URDF (``/robot_description``) from ``/joint_states`` without /tf (its URDF layer's
``jointStates`` mode) and lists ``/diagnostics``.

The Foxglove layout is built with foxglove-sdk's typed layouts module (``foxglove.layouts``);
PlotJuggler has no such library, so its XML is written here. Foxglove addresses a named array
by index (``/joint_states.effort[0]``), so the indices come from the package's own layouts
(mr_actuator_ros/interface.py); PlotJuggler names JointState series ``<topic>/<name>/<field>``.
test/test_free_swing_ros.py checks every topic, field and index against a recorded bag.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from xml.sax.saxutils import quoteattr

from ..config import config_dir
from ..interface import (CONTROLLER_STATE, CURRENT_COMMAND, JOINT_STATE_NAMES, JOINT_STATES,
                         JOINTS, SENSOR_NAMES, SENSORS, state_names)
from ..model import CLUTCHES
from .generated_files import check_files, write_files

FOXGLOVE_FILE, PLOTJUGGLER_FILE = 'mr_arm.foxglove.json', 'mr_arm.plotjuggler.xml'
COLORS = ('#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b')


def layouts_dir() -> Path:
    return config_dir().parent / 'layouts'


def _n_alpha() -> int:
    from ..control import load_controller_params
    return load_controller_params(plant='arm').adaptive.m + 1


def plots() -> list[tuple[str, str, list[tuple[str, str, str, str]]]]:
    """The plots, each (title, y-axis label, series); a series is (label, topic, field,
    name): the value of ``name`` in the JointState ``field`` array of ``topic``."""
    states = '/' + CONTROLLER_STATE
    out = []
    for joint in JOINTS:
        out.append((f'{joint} torque', 'N*m', [
            ('desired', states, 'position', f'joints/{joint}/torque_desired'),
            ('load cell', '/' + JOINT_STATES, 'effort', joint)]))
    out.append(('coil currents', 'A', [(c, '/' + CURRENT_COMMAND, 'effort', c)
                                       for c in CLUTCHES]))
    out.append(('Hall fields', 'T', [(c, '/' + SENSORS, 'position', f'{c}_field')
                                     for c in CLUTCHES]))
    out.append(('v_hat', 'A*s/T', [(c, states, 'position', f'{c}/v_hat') for c in CLUTCHES]))
    out.append(('alpha (joint1_pos)', 'T/s per T^i', [
        (f'alpha_{i}', states, 'position', f'joint1_pos/alpha_{i}') for i in range(_n_alpha())]))
    return out


def names_of(topic: str) -> list[str]:
    """The names of a topic's named array, in the order the nodes publish them."""
    if topic == '/' + CONTROLLER_STATE:
        return state_names(_n_alpha())
    if topic == '/' + JOINT_STATES:
        return list(JOINT_STATE_NAMES)
    if topic == '/' + CURRENT_COMMAND:
        return list(CLUTCHES)
    if topic == '/' + SENSORS:
        return list(SENSOR_NAMES)
    raise KeyError(topic)


def foxglove_path(topic: str, field: str, name: str) -> str:
    return f'{topic}.{field}[{names_of(topic).index(name)}]'


def foxglove_layout() -> str:
    """The Foxglove layout (JSON text), built with foxglove.layouts."""
    from foxglove import layouts as fl
    panels = []
    for title, unit, series in plots():
        panels.append(fl.SplitItem(content=fl.PlotPanel(title=title, config=fl.PlotConfig(
            y_axis_label=unit, show_legend=True, paths=[
                fl.PlotSeries(label=label, value=foxglove_path(topic, field, name),
                              timestamp_method='headerStamp', color=COLORS[i % len(COLORS)])
                for i, (label, topic, field, name) in enumerate(series)]))))
    three_d = fl.ThreeDeePanel(title='arm', config=fl.ThreeDeeConfig(
        fixed_frame='base_link', follow_tf='base_link',
        layers={'mr_arm': fl.BaseRendererUrdfLayerSettings(
            layer_id='foxglove.Urdf', label='mr_arm (robot_description)', source_type='topic',
            topic='/robot_description', control_mode='jointStates',
            joint_states_topic='/' + JOINT_STATES)},
        camera_state=fl.ThreeDeeCameraState(distance=1.5, perspective=True, phi=40.0,
                                            target=(0.0, 0.0, 0.0), theta_offset=0.0)))
    left = fl.SplitContainer(direction='column', items=[
        fl.SplitItem(proportion=2, content=three_d),
        fl.SplitItem(proportion=1, content=fl.DiagnosticsSummaryPanel(
            title='diagnostics', config=fl.DiagnosticsSummaryConfig(
                topic_to_render='/diagnostics', sort_by_level=True)))])
    layout = fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=1, content=left),
        fl.SplitItem(proportion=2, content=fl.SplitContainer(direction='column',
                                                             items=panels))]))
    return json.dumps(json.loads(layout.to_json()), indent=2) + '\n'


def layout_nodes(node):
    """Every JSON object of a Foxglove layout (parsed), depth first: its panels, configs,
    series and layers."""
    if isinstance(node, dict):
        yield node
        for v in node.values():
            yield from layout_nodes(v)
    elif isinstance(node, list):
        for v in node:
            yield from layout_nodes(v)


def plotjuggler_path(topic: str, field: str, name: str) -> str:
    """PlotJuggler's series of a JointState entry (its JointState parser: topic/name/field)."""
    return f'{topic}/{name}/{field}'


def plotjuggler_layout() -> str:
    """The PlotJuggler layout (XML text): one tab, the plots stacked."""
    areas = []
    for title, _, series in plots():
        curves = ''.join(f'       <curve name={quoteattr(plotjuggler_path(t, f, n))} '
                         f'color="{COLORS[i % len(COLORS)]}"/>\n'
                         for i, (_, t, f, n) in enumerate(series))
        areas.append(f'     <DockArea name={quoteattr(title)}>\n'
                     '      <plot style="Lines" mode="TimeSeries" flip_x="false" '
                     'flip_y="false">\n'
                     '       <range left="0" right="1" top="1" bottom="0"/>\n'
                     '       <limitY/>\n' + curves + '      </plot>\n     </DockArea>\n')
    sizes = ';'.join([format(1 / len(areas), '.6f')] * len(areas))
    return ('<?xml version=\'1.0\' encoding=\'UTF-8\'?>\n'
            '<!-- mr_actuator_ros: generated by mr_arm layouts (tools/layouts.py) -->\n'
            '<root>\n <tabbed_widget name="Main Window" parent="main_window">\n'
            '  <Tab tab_name="mr_arm" containers="1">\n   <Container>\n'
            f'    <DockSplitter orientation="-" count="{len(areas)}" sizes="{sizes}">\n'
            + ''.join(areas) +
            '    </DockSplitter>\n   </Container>\n  </Tab>\n'
            '  <currentTabIndex index="0"/>\n </tabbed_widget>\n'
            ' <use_relative_time_offset enabled="1"/>\n'
            ' <Plugins>\n  <plugin ID="DataLoad MCAP"/>\n  <plugin ID="DataLoad ROS2 bags"/>\n'
            ' </Plugins>\n</root>\n')


def series_from_bag(bag) -> tuple[dict, dict]:
    """({(topic, field, name): (t_s, values)} of every plotted series, at the header stamps;
    the /joint_states angles {joint: (t_s, rad)}) from a bag's MCAP file, decoded by
    mcap_ros2 (an independent reader)."""
    import glob

    import numpy as np
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    wanted = {(t, f, n) for _, _, series in plots() for _, t, f, n in series}
    topics = {t for t, _, _ in wanted}
    raw = {k: ([], []) for k in wanted}
    angles = {j: ([], []) for j in JOINTS}
    files = sorted(glob.glob(str(Path(bag) / '*.mcap')))
    if not files:
        raise ValueError(f'{bag}: no .mcap file (an MCAP bag of the package is needed)')
    for path in files:
        with open(path, 'rb') as fh:
            _decode(make_reader(fh, decoder_factories=[DecoderFactory()]), topics, raw, angles)
    return ({k: (np.array(a), np.array(b)) for k, (a, b) in raw.items()},
            {k: (np.array(a), np.array(b)) for k, (a, b) in angles.items()})


def _decode(reader, topics, raw, angles) -> None:
    """Append the plotted series and the joint angles of one MCAP file."""
    for _, ch, _, msg in reader.iter_decoded_messages(topics=sorted(topics)):
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        names = list(msg.name)
        for (topic, field, name), (ts, vs) in raw.items():
            if topic == ch.topic and name in names:
                ts.append(t)
                vs.append(getattr(msg, field)[names.index(name)])
        if ch.topic == '/' + JOINT_STATES:
            for j, (ts, vs) in angles.items():
                ts.append(t)
                vs.append(msg.position[names.index(j)])


def render(bag, png, link_lengths_m=None) -> Path:
    """A PNG of a bag in the layouts' arrangement, drawn with matplotlib (no GUI here to take
    a screenshot of Foxglove or PlotJuggler): the arm seen from above at instants of
    /joint_states (the 3D panel's view), then the same plots from the same series."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np
    if link_lengths_m is None:
        from ..model import load_plant_params
        link_lengths_m = load_plant_params().arm.length_m
    l1, l2 = link_lengths_m
    series, angles = series_from_bag(bag)
    span = angles['joint1'][0]
    if not span.size:
        raise ValueError(f'{bag}: no /joint_states (the arm is drawn from them)')
    lo, hi = span.min(), span.max()
    panels = plots()
    fig = plt.figure(figsize=(13, 2.0 * len(panels)))
    grid = fig.add_gridspec(len(panels), 2, width_ratios=(1, 2))
    ax = fig.add_subplot(grid[:, 0])
    t, q1 = angles['joint1']
    q2 = angles['joint2'][1]
    for i, k in enumerate(np.linspace(0, len(t) - 1, 12).astype(int)):
        x1, y1 = l1 * np.cos(q1[k]), l1 * np.sin(q1[k])
        x2, y2 = x1 + l2 * np.cos(q1[k] + q2[k]), y1 + l2 * np.sin(q1[k] + q2[k])
        ax.plot([0, x1, x2], [0, y1, y2], '-o', color=plt.cm.viridis(i / 11), lw=2, ms=3,
                label=f't = {t[k]:.2f} s' if i in (0, 11) else None)
    ax.set_aspect('equal')
    ax.set_title('arm from above (joint1, joint2 of /joint_states)')
    ax.set_xlabel('x, m')
    ax.set_ylabel('y, m')
    ax.legend(loc='lower left', fontsize=8)
    for row, (title, unit, items) in enumerate(panels):
        a = fig.add_subplot(grid[row, 1])
        for label, topic, field, name in items:
            ts, vs = series[(topic, field, name)]
            # the run's span: after a lockstep run the controller's watchdog commands 0 A,
            # stamped with the wall clock (they answer no step)
            keep = (ts >= lo) & (ts <= hi)
            a.plot(ts[keep], vs[keep], lw=1, label=label)
        a.set_title(title, fontsize=9)
        a.set_ylabel(unit)
        a.legend(loc='upper right', fontsize=7, ncol=3)
    a.set_xlabel('simulated time (header stamps), s')
    fig.suptitle(f'{Path(bag).name}: the layouts\' panels, drawn from the bag with matplotlib')
    fig.tight_layout()
    out = Path(png)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=80)
    plt.close(fig)
    return out


def generated() -> dict[str, str]:
    return {FOXGLOVE_FILE: foxglove_layout(), PLOTJUGGLER_FILE: plotjuggler_layout()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='mr_arm layouts', description=__doc__.split('\n\n')[0])
    ap.add_argument('--write', action='store_true', help='write layouts/ from the interface')
    ap.add_argument('--check', action='store_true', help='exit 1 if layouts/ is not current')
    ap.add_argument('--render', nargs=2, metavar=('BAG', 'PNG'),
                    help="draw BAG in the layouts' arrangement with matplotlib into PNG")
    args = ap.parse_args(argv)
    if args.render:
        try:
            print(f'wrote {render(*args.render)}')
        except (OSError, ValueError) as exc:
            print(f'mr_arm layouts: {exc}', file=sys.stderr)
            return 2
        return 0
    try:
        files = generated()
    except ImportError as exc:
        print(f'mr_arm layouts: {exc}: the Foxglove layout is built with foxglove-sdk '
              '(pip install foxglove-sdk==0.30.3)', file=sys.stderr)
        return 2
    if args.write:
        return write_files(files, layouts_dir())
    if args.check:
        return check_files(files, layouts_dir(), 'mr_arm layouts --write')
    for n, text in files.items():
        print(f'--- {n}\n{text}')
    return 0
