"""What every node of the package shares: parameters declared from config/<node>.yaml, the spin
loop, clean shutdown on SIGINT/SIGTERM, diagnostics helpers."""
from __future__ import annotations

import collections
import gc
import math
import signal
import threading
from collections.abc import Mapping
from types import MappingProxyType

import rclpy
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.parameter import Parameter

from mr_actuator_ros.config import ConfigError
from mr_actuator_ros.parameters import ParameterValueError, declarations
from mr_actuator_ros.realtime import fifo_middleware_threads, fifo_threads


class Settings(Mapping):
    """A node's parameters as they run, read-only: built once at start-up from the declarations
    (config/<node>.yaml), replaced as a whole by each ``ros2 param set`` that is taken. Read as
    ``settings['mode']`` or ``settings.mode``."""

    __slots__ = ('_values',)

    def __init__(self, values: dict):
        object.__setattr__(self, '_values', MappingProxyType(dict(values)))

    def __getitem__(self, name: str):
        return self._values[name]

    def __getattr__(self, name: str):
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        raise AttributeError(f'Settings are read-only ({name}): replace them with .replace()')

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f'Settings({dict(self._values)!r})'

    def replace(self, changes: dict) -> Settings:
        return Settings({**self._values, **changes})


def _as_declared(d, param: Parameter) -> Parameter:
    """``-p x:=700`` for a double is taken as 700.0 (at start-up and at run time)."""
    if d.type == 'double' and param.type_ == Parameter.Type.INTEGER:
        return Parameter(param.name, Parameter.Type.DOUBLE, float(param.value))
    return param


def declare_parameters(node, stem: str, defaults=None, validate=None, apply=None) -> Settings:
    """Declare the node's parameters from ``config/<stem>.yaml`` (mr_actuator_ros.parameters)
    and return them as :class:`Settings`, each value checked against its declaration.

    One path, as demo_nodes_py's set_parameters_callback shows it:

    - start-up: a parameter declared without a default takes ``defaults(given)[name]``, a pure
      function of the other parameters as given (``-p``) or declared (the gains of a gain set,
      the plant file's motor speed), resolved before anything is declared; so ``ros2 param get``
      shows the value in use;
    - ``ros2 param set``: pre-set converts an integer given for a double, on-set checks the
      declarations and then ``validate(settings after, changes)`` (ValueError: refused with its
      reason, nothing changed), post-set calls ``apply(settings after, changes)``, which cannot
      refuse. Read-only ones rclpy refuses itself.

    ``ros2 param describe`` shows each one's description, unit, range and read-only flag. The
    defaults are those of ``<stem>`` whatever the node is renamed to (``-r __node:=other``).
    """
    decls = declarations(stem)
    overrides = node._parameter_overrides      # rclpy has no public hook before declaration
    for name in decls:
        # ``<stem>.<name>`` (-p or a params file's /** section) is this role's own value: in one
        # process (arm_composed) a bare name reaches every node that declares it
        scoped = overrides.get(f'{stem}.{name}')
        if scoped is not None:
            overrides[name] = Parameter(name, scoped.type_, scoped.value)
    given = {}
    for name, d in decls.items():
        if name in overrides:
            o = overrides[name] = _as_declared(d, overrides[name])
            if o.value is None and d.type.endswith('_array'):
                given[name] = []            # `x: []` in a params file reaches rclpy as NOT_SET
                continue
            try:
                given[name] = d.check(o.value)
            except ParameterValueError as exc:
                raise ConfigError(f'{node.get_name()}: parameter {exc}') from None
        else:
            given[name] = d.default
    unresolved = [n for n, d in decls.items() if d.default is None and n not in overrides]
    resolved = defaults(given) if unresolved and defaults is not None else {}
    values = {}
    for name, d in decls.items():
        default = d.default
        if default is None:
            if name not in resolved and name not in overrides:
                raise ConfigError(f'{stem}: parameter {name} has no default and none resolved')
            default = resolved.get(name, given[name])
        if default == [] and d.type.endswith('_array'):
            # rclpy takes an empty list for a byte array: declare the type (unset until given)
            kind = Parameter.Type.STRING_ARRAY if d.type == 'string_array' \
                else Parameter.Type.DOUBLE_ARRAY
            value = node.declare_parameter(name, kind, _descriptor(d)).value
            value = [] if value is None else value
        else:
            value = node.declare_parameter(name, default, _descriptor(d)).value
        try:
            values[name] = d.check(value)
        except ParameterValueError as exc:
            raise ConfigError(f'{node.get_name()}: parameter {exc}') from None
    current = [Settings(values)]

    def changes_of(params) -> dict:
        return {p.name: decls[p.name].check(p.value) for p in params if p.name in decls}

    def pre_set(params):
        return [_as_declared(decls[p.name], p) if p.name in decls else p for p in params]

    def on_set(params):
        if any(p.name == 'use_sim_time' for p in params):
            return SetParametersResult(
                successful=False, reason='use_sim_time: set at start-up only (restart the node)')
        try:
            changes = changes_of(params)
        except ParameterValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if changes and validate is not None:
            try:
                validate(current[0].replace(changes), changes)
            except (ValueError, KeyError) as exc:
                return SetParametersResult(successful=False, reason=str(exc).strip('"'))
        return SetParametersResult(successful=True)

    def post_set(params):
        changes = changes_of(params)
        if changes:
            current[0] = current[0].replace(changes)
            if apply is not None:
                apply(current[0], changes)

    node.add_pre_set_parameters_callback(pre_set)
    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(post_set)
    return current[0]


def _descriptor(d) -> ParameterDescriptor:
    desc = ParameterDescriptor(description=d.description + (f' [{d.unit}]' if d.unit else ''),
                               read_only=d.read_only, additional_constraints=d.rule())
    lo = d.gt if d.gt is not None else d.lo
    if d.lo is not None and d.gt is not None:
        lo = max(d.lo, d.gt)
    if d.type == 'double' and (lo is not None or d.hi is not None):
        desc.floating_point_range = [FloatingPointRange(
            from_value=-math.inf if lo is None else float(lo),
            to_value=math.inf if d.hi is None else float(d.hi), step=0.0)]
    elif d.type == 'integer' and (lo is not None or d.hi is not None):
        desc.integer_range = [IntegerRange(
            from_value=-2 ** 63 if lo is None else int(lo),
            to_value=2 ** 63 - 1 if d.hi is None else int(d.hi), step=1)]
    return desc


Stop = threading.Event             # SIGINT/SIGTERM's flag


def spin_until_stopped(executor, stop: Stop) -> None:
    """Spin until ``stop`` is set or the context shuts down: ``spin_once`` in a loop. (The
    EventsExecutor's ``spin_until_future_complete`` on the stop's future costs less per event,
    and was withdrawn after realtime start trips in CI: docs/measurements.md.)"""
    while not stop.is_set() and rclpy.ok():
        executor.spin_once(timeout_sec=0.1)


def run(node_factory, args=None) -> int:
    """Create the node, spin it until SIGINT/SIGTERM or shutdown, then tear down cleanly.

    SIGINT/SIGTERM only set a flag, so the context stays up for the node's last work. Spinning is
    rclpy's EventsExecutor (``spin_once`` in a loop: a fraction of the SingleThreadedExecutor's
    CPU at 1 kHz here) unless the node brings its own (``make_executor()``, ``spin(executor,
    stop)``). After the stop, ``drain()`` (if any), then ``close()`` (if any), then the node is
    destroyed. ``thread_priority`` (1..99) gives every thread SCHED_FIFO and
    ``dds_thread_priority`` the middleware's threads (realtime.py); refused: time-shared, with a
    warning. Returns the exit code: 0 on a clean stop, 2 on a malformed config or parameter.
    """
    return run_nodes([node_factory], args)


def run_nodes(factories, args=None, hint=None) -> int:
    """:func:`run` for one or several nodes in one process (arm_composed): each factory is
    called with the nodes built before it, all spin on one EventsExecutor, and stop, close and
    are destroyed in reverse order. One ``thread_priority`` serves the process: the highest any
    node asks. ``hint(message)``: text added to a malformed-parameter error."""
    from rclpy.experimental.events_executor import EventsExecutor

    rclpy.init(args=args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    stop = Stop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    nodes = []
    code = 0
    try:
        for factory in factories:
            nodes.append(factory(*nodes) if nodes else factory())
        _schedule(nodes)
        # Everything built so far (modules, numba dispatchers, messages) lives for the whole
        # run: out of the collector's reach, a full collection does not stall a 1 kHz timer
        gc.collect()
        gc.freeze()
        node = nodes[0]
        single = len(nodes) == 1
        executor = node.make_executor() if single and hasattr(node, 'make_executor') \
            else EventsExecutor()
        for n in nodes:
            executor.add_node(n)
        if single and hasattr(node, 'spin'):
            node.spin(executor, stop)
        else:
            spin_until_stopped(executor, stop)
        if single and hasattr(node, 'drain') and rclpy.ok():
            node.drain()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ConfigError, ValueError, ParameterException, FileExistsError) as exc:
        # a malformed config file or parameter, an output that exists: say so, no traceback
        print(f'error: {exc}{hint(str(exc)) if hint is not None else ""}', flush=True)
        code = 2
    finally:
        for n in nodes[::-1]:
            close = getattr(n, 'close', None)
            if close is not None:
                close()
            n.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code


def _schedule(nodes) -> None:
    """SCHED_FIFO for the process's threads (``thread_priority``: the highest of its nodes') and
    its middleware threads (``dds_thread_priority``, when higher), as the parameters ask; logs
    what was applied; every node's ``scheduling`` says it for /diagnostics."""
    asking = [n for n in nodes if n.has_parameter('thread_priority')]
    if not asking:
        return
    node = max(asking, key=lambda n: n.get_parameter('thread_priority').value)
    prio = node.get_parameter('thread_priority').value
    applied, scheduling = fifo_threads(prio)
    # a warning only when SCHED_FIFO was asked for and refused
    # one call site per severity: rclpy refuses a site whose severity changes between calls
    if applied or prio == 0:
        node.get_logger().info(f'scheduling: {scheduling}')
    else:
        node.get_logger().warning(f'scheduling: {scheduling}')
    if node.has_parameter('dds_thread_priority') and \
            node.get_parameter('dds_thread_priority').value > prio:
        applied, text = fifo_middleware_threads(node.get_parameter('dds_thread_priority').value)
        scheduling += '; ' + text
        if applied:
            node.get_logger().info(f'scheduling: {text}')
        else:
            node.get_logger().warning(f'scheduling: {text}')
    for n in asking:
        n.scheduling = scheduling


def status(name: str, hardware_id: str, level, message: str, values: dict) -> DiagnosticStatus:
    """A DiagnosticStatus (``level``: DiagnosticStatus.OK/WARN/ERROR/STALE) with key/values
    formatted for humans (floats to 6 significant digits)."""
    def fmt(v):
        return f'{v:.6g}' if isinstance(v, float) else str(v)
    return DiagnosticStatus(level=level if isinstance(level, bytes) else bytes([level]),
                            name=name, hardware_id=hardware_id,
                            message=message,
                            values=[KeyValue(key=k, value=fmt(v)) for k, v in values.items()])



class RawInputs:
    """Raw subscriptions that survive any bytes: a payload the callback cannot parse
    (cdr.CdrError) or that the callback refuses (ValueError with the reason) is dropped, counted
    per topic and logged once a second; the node runs on. ``values()`` for /diagnostics."""

    def __init__(self, node):
        self.node = node
        self.refused: dict[str, int] = {}

    def guard(self, topic: str, callback):
        """``callback`` refusing and counting what it cannot use, under ``topic``'s resolved
        name (the namespace's, as the diagnostics name it)."""
        name = self.node.resolve_topic_name(topic)

        def guarded(raw: bytes):
            try:
                callback(raw)
            except ValueError as e:          # cdr.CdrError included
                self.refused[name] = self.refused.get(name, 0) + 1
                self.node.get_logger().warning(f'{name}: message refused: {e}',
                                               throttle_duration_sec=1.0)
        return guarded

    def subscribe(self, msg_type, topic: str, callback, qos):
        return self.node.create_subscription(msg_type, topic, self.guard(topic, callback), qos,
                                             raw=True)

    def values(self) -> dict:
        out = {'refused_messages': sum(self.refused.values())}
        out.update({f'refused_messages {t}': n for t, n in sorted(self.refused.items())})
        return out


class StepLink:
    """arm_composed: the step's samples and its command handed between arm_sim and
    torque_controller by a call, as a simulator calls its controller in its step
    (gz_ros2_control), instead of through a subscription of each. The messages still go out on
    their topics (for the recorder and any tool); only the two nodes' own subscriptions to each
    other's are not made, so a third publisher on mr_arm/sensors or mr_arm/current_command is
    not heard by the composed pair. In realtime each node keeps its timer: the controller
    samples on its own clock, as against hardware.

    Hand-overs run in order from one loop (a command that completes a step publishes the next
    step's samples: no recursion), ``max_run`` at a time before the executor gets its turn
    (setpoints, timers, services) and the rest resumes as an executor task."""

    def __init__(self, max_run: int = 100):
        self.to_controller_cb = self.to_simulator_cb = None     # the guarded callbacks
        self.node = None                   # whose executor resumes a long run
        self.max_run = max_run
        self._pending = collections.deque()
        self._busy = False

    def to_controller(self, raw: bytes) -> None:
        self._pending.append((self.to_controller_cb, raw))
        if not self._busy:
            self._run()

    def to_simulator(self, raw: bytes) -> None:
        self._pending.append((self.to_simulator_cb, raw))
        if not self._busy:
            self._run()

    def _run(self) -> None:
        self._busy = True
        try:
            for _ in range(self.max_run):
                if not self._pending:
                    return
                callback, raw = self._pending.popleft()
                callback(raw)
            if self._pending:
                self.node.executor.create_task(self._resume)
        finally:
            self._busy = False

    def _resume(self) -> None:
        if not self._busy:
            self._run()

