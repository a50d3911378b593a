"""``ros2 run mr_actuator_ros bag_recorder``: record the arm's topics into a rosbag2 MCAP bag.

Thin rclpy shell over :mod:`mr_actuator_ros.bag.writer` (the bag format lives there).

Parameters: config/bag_recorder.yaml (type, default, unit, range and description of each;
the tables in docs/parameters.md). ``topics`` are names or prefixes (``mr_arm`` selects
``mr_arm/...``, ``/`` everything), resolved in the node's namespace: the default (``mr_arm``,
``joint_states``, ``diagnostics``) records the arm of its namespace.

Each matching topic gets a raw subscription (``raw=True``: the CDR bytes as they arrive, never
deserialized) whose reliability and durability are adapted to what its publishers offer, as
rosbag2 does (:func:`mr_actuator_ros.bag.qos.adapt_request_to_offers`); the offered profiles
are stored in the bag. The ``poll`` executor (the default, the cheapest measured:
benchmarks/bench_recorder.py) takes every pending message of every subscription each
``poll_period_s`` in one batch; ``single`` and ``events`` are rclpy's executors (``events``
hands no message info, so publish_time = log_time there). A take only stamps and enqueues; a
writer thread does all disk I/O.

Times of a record:
- log_time: with ``use_sim_time``, the simulated clock at the take (as ``ros2 bag record
  --use-sim-time``); otherwise the message info's ``received_timestamp`` (the DDS reception
  time on the system clock, as rosbag2 logs it, unaffected by how late the sample is taken), or
  ``time.time_ns()`` at the take where the info is missing;
- publish_time: the message info's ``source_timestamp``; sequence: its
  ``publication_sequence_number``.

It publishes ``/diagnostics`` at 1 Hz (received, written, dropped, lost upstream, queue depth)
and logs a warning whenever it drops messages, sees a gap in a single publisher's sequence
numbers (messages lost before it could take them) or its queue holds more than 2 s of the
messages it receives. SIGINT/SIGTERM (nodes.common.run): every message the middleware holds is
taken (``drain``), the queue drained and the bag closed whole; per-topic counts are logged.
"""
from __future__ import annotations

import importlib
import os
import sys
import time
from datetime import datetime
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from mr_actuator_ros.bag import msgdefs
from mr_actuator_ros.bag.qos import adapt_request_to_offers, qos_from_profile
from mr_actuator_ros.bag.writer import BagRecord, BagWriter, ThreadedBagWriter
from mr_actuator_ros.nodes.common import Stop, declare_parameters, run, spin_until_stopped, status

NODE_NAME = 'bag_recorder'


def topic_selected(name: str, selectors: list[str]) -> bool:
    """True if ``name`` equals a selector or lies under it (``/a`` selects ``/a/b``)."""
    for s in selectors:
        base = s.rstrip('/')
        if name == s or name == base or name.startswith(base + '/'):
            return True
    return False


def message_class(type_name: str) -> Any:
    pkg, ns, name = msgdefs.split_type(type_name)
    return getattr(importlib.import_module(f'{pkg}.{ns}'), name)


class BagRecorder(Node):
    """The recorder node (see module docstring)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        p = declare_parameters(self, NODE_NAME)
        output = p['output']
        # relative names and prefixes resolve in the node's namespace (as a subscription's would)
        self.selectors = [s if s == '/' else self.resolve_topic_name(s.rstrip('/'))
                          for s in p['topics']]
        compression = p['compression']
        chunk_s, disc_s = p['chunk_duration_s'], p['discovery_period_s']
        self.qos_depth = p['qos_depth']
        self.executor_kind = p['executor']
        self.poll_period_s = p['poll_period_s']
        extra = {}
        for item in p['custom_data']:
            key, sep, value = item.partition('=')
            if not sep or not key:
                raise ValueError(f'bag_recorder: parameter custom_data: {item!r} is not KEY=VALUE')
            extra[key] = value
        if p['scenario']:
            extra.setdefault('scenario', p['scenario'])
        if not self.selectors:
            raise ValueError('bag_recorder: parameter topics: empty (nothing to record)')
        if not output:
            output = datetime.now().strftime('rosbag2_%Y_%m_%d-%H_%M_%S')
        self.output = os.path.abspath(output)
        writer = BagWriter(self.output, compression=compression, chunk_duration_s=chunk_s,
                           max_bag_size_bytes=p['max_bag_size_bytes'],
                           max_bag_duration_s=p['max_bag_duration_s'],
                           custom_data={'recorder': 'mr_actuator_ros bag_recorder',
                                        'topics_selected': ','.join(self.selectors), **extra})
        self.bag = ThreadedBagWriter(writer)
        self._item_fn = self._item()
        self._subs: dict[str, Any] = {}
        self._poll_list: list[tuple[Any, Any, Any]] = []
        self._skipped: set[str] = set()
        self._last = {'dropped': 0, 'lost': 0, 'received': 0, 't': time.monotonic()}
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.discover()
        wall = Clock(clock_type=ClockType.STEADY_TIME)     # also with use_sim_time
        self.create_timer(disc_s, self.discover, clock=wall)
        self.create_timer(1.0, self.publish_diagnostics, clock=wall)
        self.get_logger().info(
            f'recording {self.selectors} into {self.output} (compression {compression}, '
            f'chunks <= {chunk_s} s, executor {self.executor_kind})')

    # -- discovery -------------------------------------------------------------------------
    def discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self._subs or name in self._skipped or '/_' in name:
                continue
            if not topic_selected(name, self.selectors):
                continue
            if len(types) != 1:
                self.get_logger().warning(f'{name}: several types {types}; recording {types[0]}')
            self._subscribe(name, types[0])
        single = set()
        for name in self._subs:
            if len(self.get_publishers_info_by_topic(name)) == 1:
                single.add(name)
        self.bag.seq_check = single

    def _subscribe(self, name: str, type_name: str) -> None:
        log = self.get_logger()
        try:
            cls = message_class(type_name)
            definition = msgdefs.message_definition(type_name)
        except Exception as exc:  # noqa: BLE001 - one bad topic must not stop the recording
            log.error(f'{name}: cannot record type {type_name}: {exc}')
            self._skipped.add(name)
            return
        infos = self.get_publishers_info_by_topic(name)
        offers = [qos_from_profile(i.qos_profile) for i in infos]
        adapted = adapt_request_to_offers(offers)
        if adapted['warning']:
            log.warning(f'{name}: {adapted["warning"]}')
        th = msgdefs.type_hash_or_empty(type_name)
        if not th and infos:
            th = str(infos[0].topic_type_hash)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=self.qos_depth,
            reliability=(ReliabilityPolicy.RELIABLE if adapted['reliability'] == 'reliable'
                         else ReliabilityPolicy.BEST_EFFORT),
            durability=(DurabilityPolicy.TRANSIENT_LOCAL
                        if adapted['durability'] == 'transient_local'
                        else DurabilityPolicy.VOLATILE))
        self.bag.add_topic(name, type_name, offered_qos_profiles=offers, type_hash=th,
                           definition=definition)
        cb = self._callback(name)
        sub = self.create_subscription(cls, name, cb, qos, raw=True)
        self._subs[name] = sub
        self._poll_list.append((sub, cls, name))
        log.info(f'recording {name} [{type_name}] ({adapted["reliability"]}, '
                 f'{adapted["durability"]}, {len(infos)} publisher(s))')

    def _item(self) -> Any:
        """The function ``(topic, data, info) -> BagRecord`` that stamps a taken message (the
        times the module docstring names)."""
        now = time.time_ns
        if self.get_parameter('use_sim_time').value:
            # simulated time, as `ros2 bag record --use-sim-time`: log time = the node's ROS clock
            # (/clock) at the take; the publish time is a wall-clock stamp, so it is not kept
            clock = self.get_clock()

            def item(topic: str, data: bytes, info: dict | None) -> BagRecord:
                t = clock.now().nanoseconds
                return BagRecord(topic, t, t, data,
                                 (info['publication_sequence_number'] or 0) if info else 0)
            return item

        def item(topic: str, data: bytes, info: dict | None) -> BagRecord:
            if info is None:                       # the events executor hands no info
                t = now()
                return BagRecord(topic, t, t, data, 0)
            # log time = the DDS reception time of this sample (not when it was taken: 'poll'
            # takes in batches); publish time = the writer's source timestamp
            t = info['received_timestamp'] or now()
            return BagRecord(topic, t, info['source_timestamp'] or t, data,
                             info['publication_sequence_number'] or 0)
        return item

    def _callback(self, name: str) -> Any:
        """The subscription callback of the 'single' and 'events' executors: one message."""
        put, item = self.bag.put_many, self._item_fn
        if self.executor_kind == 'events':
            def cb(data: bytes) -> None:
                put([item(name, data, None)])
        else:
            # both arguments required: rclpy's executor hands the message info only to a
            # callback that takes two (a default-valued one got none, and sequence 0)
            def cb(data: bytes, info: dict) -> None:
                put([item(name, data, info)])
        return cb

    def poll_once(self) -> int:
        """Take every pending message of every subscription ('poll' mode) and enqueue them as
        one batch (one wake-up of the writer thread); returns how many."""
        batch = []
        add, item = batch.append, self._item_fn
        for sub, cls, name in self._poll_list:
            handle = sub.handle
            with handle:
                while True:
                    r = handle.take_message(cls, True)
                    if r is None:
                        break
                    add(item(name, r[0], r[1]))
        if batch:
            self.bag.put_many(batch)
        return len(batch)

    # -- spinning (nodes.common.run) -------------------------------------------------------
    def make_executor(self):
        if self.executor_kind == 'events':
            from rclpy.experimental.events_executor import EventsExecutor
            return EventsExecutor()
        return SingleThreadedExecutor()

    def spin(self, executor, stop: Stop) -> None:
        """'poll': every ``poll_period_s`` a take of everything pending, the executor spun at
        100 Hz for the timers (discovery, diagnostics) and /clock; else the executor alone."""
        if self.executor_kind != 'poll':
            spin_until_stopped(executor, stop)
            return
        next_spin = 0.0
        while not stop.is_set() and rclpy.ok():
            t = time.monotonic()
            self.poll_once()
            if t >= next_spin:
                next_spin = t + 0.01
                executor.spin_once(timeout_sec=0.0)
            left = self.poll_period_s - (time.monotonic() - t)
            if left > 0:
                time.sleep(left)

    def drain(self) -> None:
        """After SIGINT/SIGTERM: take what the middleware still holds, until the readers are
        empty (a lagging recorder would otherwise lose the run's last messages)."""
        while self.poll_once():
            pass

    # -- diagnostics -----------------------------------------------------------------------
    def stats(self) -> dict:
        b = self.bag
        w = b.writer
        return {'received': sum(b.received.values()), 'written': b.written,
                'dropped': sum(b.dropped.values()), 'lost': sum(b.lost_upstream.values()),
                'queue_depth': b.queue_depth, 'max_queue_depth': b.max_depth,
                'files': len(w.files), 'topics': len(self._subs)}

    def publish_diagnostics(self) -> None:
        s = self.stats()
        b = self.bag
        level, msg = DiagnosticStatus.OK, 'recording'
        problems = []
        if b.error is not None:
            level, msg = DiagnosticStatus.ERROR, f'writer failed: {b.error!r}'
        if s['dropped'] > self._last['dropped']:
            problems.append(f'dropped {s["dropped"] - self._last["dropped"]} messages '
                            '(writer queue full)')
        if s['lost'] > self._last['lost']:
            problems.append(f'{s["lost"] - self._last["lost"]} messages lost before the '
                            'recorder took them (publisher sequence gaps)')
        now = time.monotonic()
        rate = (s['received'] - self._last['received']) / max(now - self._last['t'], 1e-3)
        if s['queue_depth'] > max(2.0 * rate, 1000):       # > 2 s of what arrives (msg/s)
            problems.append(f'writer queue at {s["queue_depth"]} messages (over 2 s of the '
                            f'{rate:.0f} msg/s received): disk too slow')
        if problems and level == DiagnosticStatus.OK:
            level, msg = DiagnosticStatus.WARN, 'cannot keep up: ' + '; '.join(problems)
        if problems:
            self.get_logger().warning(msg)
        self._last = {'dropped': s['dropped'], 'lost': s['lost'], 'received': s['received'],
                      't': now}
        values = dict(s, scheduling=getattr(self, 'scheduling', 'SCHED_OTHER'))
        for name in sorted(self._subs):
            values[name] = (f'received={b.received.get(name, 0)} written={w_count(b, name)} '
                            f'dropped={b.dropped.get(name, 0)} '
                            f'lost={b.lost_upstream.get(name, 0)}')
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status = [status(f'{NODE_NAME}: {self.output}', '', level, msg, values)]
        self.diag_pub.publish(arr)

    def close(self) -> dict:
        """Drain and close the bag; returns per-topic counts (also logged)."""
        b = self.bag
        try:
            b.close()
        except RuntimeError as exc:
            self._say(f'{exc}', error=True)
        report = {n: {'received': b.received.get(n, 0), 'written': w_count(b, n),
                      'dropped': b.dropped.get(n, 0), 'lost': b.lost_upstream.get(n, 0)}
                  for n in sorted(b.writer.counts)}
        for n, r in report.items():
            self._say(f'{n}: {r}')
        self._say(f'bag closed: {self.output} '
                  f'({sum(r["written"] for r in report.values())} messages)')
        return report

    def _say(self, msg: str, error: bool = False) -> None:
        """Log; after SIGINT/SIGTERM shut the context down, print instead (no /rosout)."""
        if self.context.ok():
            if error:       # one call site per severity (rclpy refuses a site that changes it)
                self.get_logger().error(msg)
            else:
                self.get_logger().info(msg)
        else:
            print(f'[{"ERROR" if error else "INFO"}] [{NODE_NAME}]: {msg}', file=sys.stderr,
                  flush=True)


def w_count(b: ThreadedBagWriter, name: str) -> int:
    return b.writer.counts.get(name, 0)


def main(args: list[str] | None = None) -> int:
    return run(BagRecorder, args)


if __name__ == '__main__':
    sys.exit(main(sys.argv))
