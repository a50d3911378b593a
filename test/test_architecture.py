"""The shape of the code: a pure core (no rclpy) under a thin ROS shell, no import circles
between modules (function-level imports included), and arrows between the packages that only
point down (nodes and tools on top, the core below)."""
import ast
from pathlib import Path

from rosutil import ROOT

PKG = Path(ROOT) / 'mr_actuator_ros'
SHELL = {'nodes', 'tools', 'cli'}                      # may use rclpy
ROS_MODULES = ('rclpy', 'rosidl', 'rcl_interfaces', 'std_msgs', 'sensor_msgs', 'diagnostic_msgs',
               'std_srvs', 'rosgraph_msgs', 'launch')


def _modules() -> dict:
    out = {}
    for p in PKG.rglob('*.py'):
        parts = list(p.relative_to(PKG.parent).with_suffix('').parts)
        if parts[-1] == '__init__':
            parts = parts[:-1]
        out['.'.join(parts)] = p
    return out


def _imports(name: str, path: Path, mods: dict) -> tuple[set, set]:
    """(package modules imported, external top-level modules imported), at any depth."""
    pkg = name if path.name == '__init__.py' else name.rsplit('.', 1)[0]
    inner, outer = set(), set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split('.')[:len(pkg.split('.')) - node.level + 1]
                mod = '.'.join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ''
            if mod.split('.')[0] == 'mr_actuator_ros':
                for a in node.names:
                    inner.add(f'{mod}.{a.name}' if f'{mod}.{a.name}' in mods else mod)
            else:
                outer.add(mod.split('.')[0])
        elif isinstance(node, ast.Import):
            for a in node.names:
                (inner if a.name.split('.')[0] == 'mr_actuator_ros' else outer).add(
                    a.name if a.name.split('.')[0] == 'mr_actuator_ros' else a.name.split('.')[0])
    return {m for m in inner if m in mods and m != name}, outer


def _graph():
    mods = _modules()
    g, ext = {}, {}
    for name, path in mods.items():
        g[name], ext[name] = _imports(name, path, mods)
    return g, ext


def _top(m: str) -> str:
    parts = m.split('.')
    return parts[1] if len(parts) > 1 else parts[0]


def _cycles(g: dict) -> list:
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in g.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))
    for v in list(g):
        if v not in index:
            visit(v)
    return found


def test_the_core_does_not_import_ros():
    g, ext = _graph()
    bad = {m: sorted(e & set(ROS_MODULES)) for m, e in ext.items()
           if _top(m) not in SHELL and e & set(ROS_MODULES)}
    assert not bad, bad


def test_no_import_circles_between_modules():
    g, _ = _graph()
    assert _cycles(g) == []


def test_arrows_between_packages_point_down():
    g, _ = _graph()
    top = {}
    for a, bs in g.items():
        for b in bs:
            if _top(a) != _top(b):
                top.setdefault(_top(a), set()).add(_top(b))
    assert _cycles(top) == [], top
    for core in set(top) - SHELL:
        assert not top.get(core, set()) & SHELL, (core, top[core])
    assert 'experiments' not in top.get('analysis', set())         # analysis below experiments


def test_the_checks_can_fail(tmp_path):
    """The cycle finder finds a planted circle and the import reader a planted import."""
    assert _cycles({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': set()}) == [['a', 'b', 'c']]
    probe = tmp_path / 'x.py'
    probe.write_text('import rclpy\ndef f():\n    from .y import z\n')
    inner, outer = _imports('mr_actuator_ros.x', probe,
                            {'mr_actuator_ros.x': None, 'mr_actuator_ros.y': None})
    assert 'rclpy' in outer and inner == {'mr_actuator_ros.y'}


def test_each_logging_call_site_has_one_severity():
    """rclpy refuses a logging call site whose severity changes between calls ("Logger severity
    cannot be changed between calls"): ``(log.info if ok else log.warning)(msg)`` raises on its
    first call of the other severity (a cancelled ~/calibrate after a successful one answered
    with an empty message). No call in the package picks its logging method by a condition."""
    found = []
    for p in PKG.rglob('*.py'):
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.IfExp) and any(
                    isinstance(b, ast.Attribute) and isinstance(b.value, ast.Call)
                    and getattr(b.value.func, 'attr', '') == 'get_logger'
                    for b in (node.func.body, node.func.orelse)):
                found.append(f'{p.relative_to(PKG.parent)}:{node.lineno}')
    assert not found, found
