"""The paper's 2-DOF experiments over ROS: the package's executables as separate processes.

``run_over_ros`` starts ``arm_sim``, ``torque_controller`` and ``bag_recorder``
from the colcon install (the executables ``ros2 run`` would start) on a ROS domain of its own,
localhost only; waits until they are connected; starts ``torque_reference`` with the scenario's
trajectory; runs for the duration; stops them in order with SIGINT (reference, recorder,
controller, simulator); and computes the summary from the recorded bag with the same analysis
``mr_arm analyze`` uses. Writes DIR/summary.json (the keys of the offline run), DIR/bag/ and
DIR/logs/.

``calibrate_over_ros`` is the lab's calibration before it: torque_controller's ~/calibrate
action on a blocked arm_sim in lockstep, from step 0 (the same calibration as ``mr_arm
calibrate`` offline with that seed); ``run_over_ros(..., calibration='auto')`` runs it first.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from mr_actuator_ros.experiments.composition import (DEFAULT_COMPOSITION, arm_keys,
                                                     controller_readers, resolve, start_arm)
from mr_actuator_ros.experiments.processes import ProcessSet
from mr_actuator_ros.control.deployment import Deployment
from mr_actuator_ros.control.trajectories import Constant
from mr_actuator_ros.scenarios import get_scenario, is_impedance
from mr_actuator_ros.model import CLUTCHES

CONNECT_TIMEOUT_S = 60.0


class _GraphProbe:
    """An rclpy node on the run's domain that looks at the graph and, in lockstep, at /clock
    (best effort, depth 1: it reads the newest simulated time when asked, nothing more)."""

    def __init__(self, domain_id: int, clock: bool = False):
        import rclpy
        from rclpy.node import Node
        self.ctx = rclpy.Context()
        self.ctx.init(domain_id=domain_id)
        self.node = Node('mr_arm_experiment', context=self.ctx)
        self.sim_ns = -1
        self.executor = None
        if clock:
            from rclpy.executors import SingleThreadedExecutor
            from rclpy.qos import QoSProfile, ReliabilityPolicy
            from rosgraph_msgs.msg import Clock
            from mr_actuator_ros import cdr

            def cb(raw: bytes):
                self.sim_ns = cdr.stamp_ns(raw)   # Clock: one builtin_interfaces/Time
            self.node.create_subscription(Clock, '/clock', cb, QoSProfile(
                depth=1, reliability=ReliabilityPolicy.BEST_EFFORT), raw=True)
            self.executor = SingleThreadedExecutor(context=self.ctx)
            self.executor.add_node(self.node)

    def sim_time_ns(self) -> int:
        """The newest /clock seen, int ns (-1 before the first)."""
        if self.executor is not None:
            self.executor.spin_once(timeout_sec=0.0)
        return self.sim_ns

    def subscribers(self, topic: str) -> int:
        return self.node.count_subscribers(topic)

    def publishers(self, topic: str) -> int:
        return self.node.count_publishers(topic)

    def close(self):
        if self.executor is not None:
            self.executor.shutdown()
        self.node.destroy_node()
        self.ctx.shutdown()


def rss_mb(pid: int) -> float | None:
    """Resident memory of a process, MB (None once it is gone)."""
    try:
        with open(f'/proc/{pid}/status') as f:
            for line in f:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def _wait(predicate, timeout_s: float, what: str, procs: ProcessSet, memory: dict | None = None):
    """Poll ``predicate`` every 0.1 s; a process that exits is an error. ``memory``: each
    process's resident memory is appended there once a second ({key: [MB, ...]})."""
    end = time.monotonic() + timeout_s
    next_rss = 0.0
    while time.monotonic() < end:
        if memory is not None and time.monotonic() >= next_rss:
            next_rss = time.monotonic() + 1.0
            for key, proc in procs.procs.items():
                mb = rss_mb(proc.pid)
                if mb is not None:
                    memory.setdefault(key, []).append(mb)
        for key in procs.procs:
            if not procs.alive(key):
                raise RuntimeError(f'{key} exited with code {procs.procs[key].returncode} '
                                   f'while waiting for {what} (see its log in {procs.log_dir})')
        if predicate():
            return
        time.sleep(0.1)
    raise TimeoutError(f'timed out after {timeout_s:g} s waiting for {what}')


def calibrate_over_ros(out_file, seed: int = 0, log_dir=None, **settings) -> dict:
    """The arm's calibration through torque_controller's ~/calibrate action (rclpy's action
    client, as ``ros2 action send_goal``): arm_sim (blocked, lockstep, ``seed``) and
    torque_controller on a domain of their own; the goal is accepted before step 0 (arm_sim
    waits for this client's reader of the samples). ``settings``: the goal's ramp_s, demag_s,
    zero_s (s; default the procedure's). Writes ``out_file`` (never overwritten); returns the
    action's result as a dict. RuntimeError with the action's message if it fails."""
    import rclpy
    from action_msgs.msg import GoalStatus
    from rclpy.action import ActionClient
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from mr_actuator_interfaces.action import Calibrate
    from mr_actuator_ros.control.calibration_procedure import CalibrationProcedure
    from mr_actuator_ros.model import load_plant_params
    from mr_actuator_ros.model.clutch import CLUTCH_DIR, CLUTCH_JOINT

    out_file = Path(out_file).resolve()
    if out_file.exists():
        raise FileExistsError(f'{out_file}: exists; a calibration is never overwritten')
    arm = load_plant_params().arm
    sim_s = CalibrationProcedure(arm.clutches, CLUTCH_JOINT, CLUTCH_DIR, arm.dt_s,
                                 **settings).total_steps * arm.dt_s
    with ProcessSet(log_dir=log_dir) as procs:
        ctx = rclpy.Context()
        ctx.init(domain_id=procs.domain_id)
        node = Node('mr_arm_calibrate', context=ctx)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)

        def spin_until(predicate, timeout_s: float, what: str):
            end = time.monotonic() + timeout_s
            while not predicate():
                for key in procs.procs:
                    if not procs.alive(key):
                        raise RuntimeError(f'{key} exited while waiting for {what}'
                                           + (f' (its log in {procs.log_dir})' if log_dir else ''))
                if time.monotonic() > end:
                    raise TimeoutError(f'timed out after {timeout_s:g} s waiting for {what}')
                executor.spin_once(timeout_sec=0.05)
        try:
            procs.start('torque_controller', params={'use_sim_time': True})
            procs.start('arm_sim', params={'seed': seed, 'mode': 'blocked', 'timing': 'lockstep',
                                           'wait_for_subscribers': 2})
            client = ActionClient(node, Calibrate, '/torque_controller/calibrate')
            spin_until(client.server_is_ready, CONNECT_TIMEOUT_S, 'the ~/calibrate action')
            goal = Calibrate.Goal(output_file=str(out_file),
                                  **{k: float(v) for k, v in settings.items()})
            result = _send_until_running(client, goal, spin_until)
            node.create_subscription(JointState, '/mr_arm/sensors', lambda _: None, QoSProfile(
                depth=1, reliability=ReliabilityPolicy.BEST_EFFORT), raw=True)
            spin_until(result.done, CONNECT_TIMEOUT_S + LOCKSTEP_MAX_WALL_PER_SIM * sim_s,
                       f'the calibration ({sim_s:g} s simulated)')
            r = result.result()
            if r.status != GoalStatus.STATUS_SUCCEEDED:
                raise RuntimeError(f'calibration over ROS: {r.result.message}')
            for key in ('torque_controller', 'arm_sim'):
                procs.stop(key, timeout_s=20.0)
        finally:
            executor.shutdown()
            node.destroy_node()
            ctx.shutdown()
    return _calibration_result(r.result, seed)


def await_action_replies(client, goal_type, spin, attempts: int = 12,
                         wait_s: float = 5.0) -> bool:
    """Send ``goal_type(ramp_s=-1)``, a goal ~/calibrate refuses (nothing runs, nothing is
    written), until one is answered with its result; False after ``attempts`` (each up to
    ``wait_s`` s per reply). ``server_is_ready`` sees the server's request readers, not its
    replies' way back, and a reply sent before that match completes is lost (20 s without an
    answer once in a fresh-clone run). ``spin(predicate, timeout_s) -> bool`` spins the
    client's node until the predicate holds."""
    for _ in range(attempts):
        sent = client.send_goal_async(goal_type(output_file='/nonexistent/x', ramp_s=-1.0))
        if spin(sent.done, wait_s):
            if spin(sent.result().get_result_async().done, wait_s):
                return True
    return False


def _send_until_running(client, goal, spin_until):
    """Send the ~/calibrate goal until it runs (it waits for step 0); its result future. The
    goal is refused until the controller has read arm_sim's mode (/diagnostics, 1 Hz): sent
    again every 0.5 s, for CONNECT_TIMEOUT_S of wall time. RuntimeError for another refusal.
    First the replies' way back is made sure of (:func:`await_action_replies`)."""
    def answered(predicate, timeout_s: float) -> bool:
        try:
            spin_until(predicate, timeout_s, 'an answer of ~/calibrate')
            return True
        except TimeoutError:
            return False
    if not await_action_replies(client, type(goal), answered):
        raise TimeoutError('calibration over ROS: ~/calibrate answered no goal in 2 min')
    deadline = time.monotonic() + CONNECT_TIMEOUT_S
    while True:
        sent = client.send_goal_async(goal)
        spin_until(sent.done, CONNECT_TIMEOUT_S, 'the goal to be accepted')
        result = sent.result().get_result_async()
        end = time.monotonic() + 0.5
        spin_until(lambda r=result, e=end: r.done() or time.monotonic() > e, 1.0, 'the goal')
        if not result.done():
            return result                               # running: it waits for step 0
        message = result.result().result.message
        if 'no mode from arm_sim' not in message:       # arm_sim's first /diagnostics
            raise RuntimeError(f'calibration over ROS: {message}')
        if time.monotonic() > deadline:
            raise TimeoutError(f'calibration over ROS: {message} after '
                               f'{CONNECT_TIMEOUT_S:g} s')
        pause = time.monotonic() + 0.5
        spin_until(lambda p=pause: time.monotonic() > p, 1.0, "arm_sim's /diagnostics")


def _calibration_result(res, seed: int) -> dict:
    """The Calibrate action's result as a dict, per clutch."""
    return {'file': res.file, 'sha256': res.sha256, 'message': res.message, 'seed': seed,
            'op_torque_nm': res.op_torque_nm, 'clutches': {
                name: {'hall_zero_t': res.hall_zero_t[k], 'b_fit_max_t': res.b_fit_max_t[k],
                       'fit_residual_nm': res.fit_residual_nm[k], 'op_field_t': res.op_field_t[k],
                       'op_residual_nm': res.op_residual_nm[k]}
                for k, name in enumerate(res.clutches)}}


TIMINGS = ('lockstep', 'realtime')
OFF_PATH_NICE = 10
# a lockstep run slower than this many wall seconds per simulated second (plus start-up) is
# reported as stuck rather than waited for
LOCKSTEP_MAX_WALL_PER_SIM = 20.0


def run_over_ros(scenario_name: str, controller: str, duration_s: float | None, out_dir,
                 seed: int = 0, compression: str = 'none',
                 controller_params: dict | None = None, timing: str = 'lockstep',
                 real_time_factor: float = 0.0, calibration: str | None = None,
                 calibration_settings: dict | None = None,
                 composition: str = DEFAULT_COMPOSITION) -> dict:
    """Run one scenario over ROS, recorded; returns the summary dict (also written to
    summary.json), computed from the bag.
    ``timing``: ``lockstep`` (simulated time: arm_sim owns /clock and waits for the
    controller's answer to every step; the paper's platform and gains, deterministic) or
    ``realtime`` (wall clocks; the ros deployment's gains). ``controller_params``: extra
    torque_controller parameters (e.g. gains to try). ``calibration``: a calibration YAML of
    ``mr_arm calibrate --plant arm``, handed to the controller (``calibration_file``), or
    ``'auto'``: calibrate over ROS first (:func:`calibrate_over_ros`, same seed) into
    DIR/calibration.yaml (``calibration_settings``: the goal's ramp_s, demag_s, zero_s).
    ``composition``: ``composed`` (arm_sim and torque_controller in one process, arm_composed),
    ``separate``, or ``auto``: composed in lockstep, separate in realtime
    (experiments/composition.py)."""
    if timing not in TIMINGS:
        raise ValueError(f'timing: must be one of {TIMINGS}, got {timing!r}')
    composition = resolve(composition, timing)
    scenario = get_scenario(scenario_name)
    out = Path(out_dir)
    calibration, cal = _calibration_for(scenario, calibration, out, seed, calibration_settings)
    if calibration is not None:
        controller_params = {**(controller_params or {}), 'calibration_file': calibration}
    duration = _checked_duration(scenario, timing, duration_s)
    bag = out / 'bag'
    if bag.exists():
        raise FileExistsError(f'{bag}: exists; bags are never overwritten (choose another --out)')
    out.mkdir(parents=True, exist_ok=True)
    started = time.time()
    custom = _bag_custom_data(scenario, controller, seed, duration, timing, calibration, cal)
    custom.append(f'composition={composition}')
    j2 = scenario.joint2_reference
    # the controller holds joint 2 at 0 N*m without a setpoint; anything else is streamed
    joint2_streamed = not (isinstance(j2, Constant) and j2.value_nm == 0.0)
    memory = {}
    with ProcessSet(log_dir=out / 'logs') as procs:
        probe = _GraphProbe(procs.domain_id, clock=timing == 'lockstep')
        try:
            if timing == 'lockstep':
                _start_lockstep(procs, probe, scenario, controller, duration, seed, compression,
                                controller_params, custom, bag, joint2_streamed, real_time_factor,
                                composition)
                end_ns = (round(duration * scenario.rate_hz) - 1) * round(1e9 / scenario.rate_hz)
                limit = CONNECT_TIMEOUT_S + LOCKSTEP_MAX_WALL_PER_SIM * duration
                _wait(lambda: probe.sim_time_ns() >= end_ns, limit,
                      f'the lockstep simulation to reach t = {duration:g} s', procs, memory)
                time.sleep(1.5)       # the recorder takes the last steps, a last /diagnostics
            else:
                _start_realtime(procs, probe, scenario, controller, duration, seed, compression,
                                controller_params, custom, bag, joint2_streamed, composition)
                t_end = time.monotonic() + duration + 1.0
                _wait(lambda: time.monotonic() >= t_end, duration + 5.0,
                      f'the {duration:g} s realtime run', procs, memory)
            codes = {}
            for key in [k for k in procs.procs if k.startswith('torque_reference')] + \
                    ['bag_recorder'] + arm_keys(procs):
                codes[key] = procs.stop(key, timeout_s=20.0)
        finally:
            probe.close()
    bad = {k: c for k, c in codes.items() if c != 0}
    if bad:
        raise RuntimeError(f'processes did not stop cleanly: {bad} (logs in {out / "logs"})')
    summary = _summary_of_bag(bag, scenario, controller, timing, calibration, out / 'logs')
    summary['composition'] = composition
    # resident memory per process, from a third of the run (start-up and warm-up done) to its end
    summary['memory_mb'] = {k: {'at_third': v[len(v) // 3], 'at_end': v[-1],
                                'growth': v[-1] - v[len(v) // 3]}
                            for k, v in memory.items() if len(v) >= 3}
    summary['wall_s'] = time.time() - started
    summary['bag'] = str(bag)
    (out / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    return summary


def _calibration_for(scenario, calibration, out: Path, seed: int, settings):
    """(the calibration file's resolved path or None, its Calibration or None): ``'auto'``
    calibrates over ROS first into ``out``/calibration.yaml; a bad file fails here, clearly."""
    if calibration == 'auto':
        if scenario.plant != 'arm':
            raise ValueError(f'scenario {scenario.name!r}: over ROS only the arm is simulated')
        out.mkdir(parents=True, exist_ok=True)
        calibration = calibrate_over_ros(out / 'calibration.yaml', seed=seed,
                                         log_dir=out / 'logs_calibration',
                                         **(settings or {}))['file']
    if calibration is None:
        return None, None
    from mr_actuator_ros.control.calibration import load_calibration
    cal = load_calibration(calibration, 'arm')
    return str(Path(calibration).resolve()), cal


def _checked_duration(scenario, timing: str, duration_s) -> float:
    """The run's duration, s (the scenario's if not given); ValueError for what cannot run."""
    if scenario.plant != 'arm':
        raise ValueError(f'scenario {scenario.name!r} runs on the {scenario.plant} plant; over '
                         'ROS only the 2-DOF arm (arm_sim) is simulated: use --offline')
    if timing not in TIMINGS:
        raise ValueError(f'timing: must be one of {TIMINGS}, got {timing!r}')
    duration = float(duration_s or scenario.duration_s)
    if duration <= scenario.settle_s:
        raise ValueError(f'--duration {duration:g} s must exceed the settle window '
                         f'{scenario.settle_s:g} s of {scenario.name}')
    return duration


def _bag_custom_data(scenario, controller, seed, duration, timing, calibration, cal) -> list:
    """The recorder's ``custom_data`` (metadata.yaml): what the run was, and its calibration."""
    custom = [f'scenario={scenario.name}', f'controller={controller}', f'seed={seed}',
              f'duration_s={duration:g}', f'settle_s={scenario.settle_s:g}', f'timing={timing}',
              f'calibration={calibration or ""}']
    if calibration is not None:
        from mr_actuator_ros.control.calibration import file_sha256
        residuals = {n: c.figures.get('fit_residual_nm') for n, c in cal.clutches.items()}
        custom += [f'calibration_sha256={file_sha256(calibration)}',
                   f'calibration_fit_residual_nm={json.dumps(residuals)}']
    return custom


def _summary_of_bag(bag: Path, scenario, controller: str, timing: str, calibration,
                    logs: Path) -> dict:
    """The run's summary from its bag (the offline summary's keys, the flags, the lockstep
    counters); its problems printed as warnings."""
    import sys

    from mr_actuator_ros.analysis.bag_analysis import analyze_bag
    result = analyze_bag(bag, settle_s=scenario.settle_s)
    analysis = result.to_json()
    analysis.update(current_figures(result, scenario))
    summary = summary_from_analysis(analysis, scenario, controller)
    lockstep = timing == 'lockstep'
    summary.update(over_ros=True, timing=timing, calibration=calibration,
                   recording=analysis['recording'],
                   lockstep=lockstep_figures(result.data) if lockstep else None,
                   flags=analysis['flags'])
    summary['run_ok'] = analysis['flags']['run_ok'] and \
        (summary['lockstep'] is None or bool(summary['lockstep']['ok']))
    if lockstep and summary['lockstep']['lockstep_faults']:
        print(f"mr_arm experiment: warning: {summary['lockstep']['lockstep_faults']} lockstep "
              f"fault(s): a joint went without commands for lockstep_timeout_s; see "
              f"{logs}", file=sys.stderr)
    first = (summary['lockstep'] or {}).get('first_recorded_stamp_ns')
    if lockstep and first:
        print(f'mr_arm experiment: warning: the bag begins at {first * 1e-9:g} s of simulated '
              'time, not at step 0: the recorder lost the head of the run', file=sys.stderr)
    if not summary['run_ok']:
        for problem in analysis['flags']['problems'] or ['lockstep counters: see summary.json']:
            print(f'mr_arm experiment: warning: {problem}; RMSE suspect (logs in {logs})',
                  file=sys.stderr)
    return summary


def _start_lockstep(procs, probe, scenario, controller, duration, seed, compression,
                    controller_params, custom, bag, joint2_streamed, rtf,
                    composition: str = 'separate'):
    """Controller, recorder and references first (all on simulated time); arm_sim last, which
    sends step 0 once the controller and the recorder subscribe to every sample topic and every
    reference's stream has begun. Composed, the recorder and the references first, then
    arm_composed (its controller is up before its simulator's start timer first runs)."""
    sim = {'use_sim_time': True}
    joints = ['joint1'] + (['joint2'] if joint2_streamed else [])
    # an impedance reference answers each sample (it reads mr_arm/sensors): the controller
    # awaits its stream from step 0 (arm_sim counts it begun once it reads the samples)
    law = {j: is_impedance(scenario.reference if j == 'joint1' else scenario.joint2_reference)
           for j in joints}
    laws = sum(law.values())
    ctl = {'mode': controller, 'pid_scenario': scenario.name,
           **({'await_setpoint_streams': len(joints)} if laws else {}),
           **(controller_params or {})}
    if composition == 'separate':
        procs.start('torque_controller', params={**sim, **ctl})
    # the recorder (1 s of publisher history) and the references (lead_steps ahead) are off the
    # step's critical path: niced, they do not preempt the simulator and the controller
    # its middleware threads at SCHED_FIFO: niced and time-shared, they starve under load until
    # the publishers' 1000-sample histories overrun (docs/measurements.md)
    procs.start('bag_recorder', params={**sim, 'output': str(bag), 'compression': compression,
                                        'custom_data': custom, 'dds_thread_priority': 60},
                nice=OFF_PATH_NICE)
    for joint in joints:
        key = 'torque_reference' if joint == 'joint1' else 'torque_reference_joint2'
        procs.start('torque_reference', key=key, node_name=key,
                    # the controller, the recorder and arm_sim (which awaits the stream)
                    params={**sim, 'scenario': scenario.name, 'joint': joint,
                            'duration_s': duration, 'wait_for_subscribers': 3},
                    nice=0 if law[joint] else OFF_PATH_NICE)     # a law is on the step's path
    arm = {'seed': seed, 'mode': scenario.plant_mode, 'timing': 'lockstep',
           'end_time_s': duration, 'wait_for_subscribers': 2, 'wait_for_recorders': 1,
           # the controller's and recorder's TimeSource, the references
           'wait_for_clock_subscribers': 2 + len(joints),
           'wait_for_setpoint_streams': len(joints), 'real_time_factor': float(rtf)}
    if composition == 'composed':
        # the recorder subscribes to a topic once it sees a publisher: the loop's, once
        # arm_composed is up (arm_sim's step 0 waits for it)
        _wait(lambda: probe.publishers('/mr_arm/torque_setpoint') >= len(joints) and
              probe.subscribers('/mr_arm/torque_setpoint') >= 1,
              CONNECT_TIMEOUT_S, 'bag_recorder and torque_reference to connect', procs)
        start_arm(procs, composition, arm, ctl)
        return
    _wait(lambda: probe.subscribers('/mr_arm/torque_setpoint') >= 2 and
          probe.publishers('/mr_arm/torque_setpoint') >= len(joints) and
          probe.subscribers('/mr_arm/controller_state') >= 1,
          CONNECT_TIMEOUT_S, 'torque_controller, bag_recorder and torque_reference to connect',
          procs)
    procs.start('arm_sim', params=arm)


def _start_realtime(procs, probe, scenario, controller, duration, seed, compression,
                    controller_params, custom, bag, joint2_streamed,
                    composition: str = 'separate'):
    start_arm(procs, composition, {'seed': seed, 'mode': scenario.plant_mode},
              {'mode': controller, 'pid_scenario': Deployment.ROS.pid_key(scenario.name),
               **(controller_params or {})}, ctl_first=False)
    procs.start('bag_recorder', params={'output': str(bag), 'compression': compression,
                                        'custom_data': custom})
    # the recorder, and the controller unless it takes the samples by a call (composed)
    readers = 1 + controller_readers(composition)
    _wait(lambda: probe.subscribers('/mr_arm/sensors') >= readers and
          probe.subscribers('/mr_arm/controller_state') >= 1,
        CONNECT_TIMEOUT_S, 'arm_sim, torque_controller and bag_recorder to connect', procs)
    procs.start('torque_reference', params={'scenario': scenario.name, 'duration_s': duration,
                                            'wait_for_subscribers': 2})
    if joint2_streamed:
        procs.start('torque_reference', key='torque_reference_joint2',
                    params={'scenario': scenario.name, 'joint': 'joint2',
                            'duration_s': duration, 'wait_for_subscribers': 2},
                    node_name='torque_reference_joint2')
    # the reference starts its trajectory (t = 0) once the controller and the recorder match
    _wait(lambda: probe.publishers('/mr_arm/torque_setpoint') >= 1 + int(joint2_streamed) and
          probe.subscribers('/mr_arm/torque_setpoint') >= 2,
          CONNECT_TIMEOUT_S, 'torque_reference', procs)


def lockstep_figures(data) -> dict:
    """arm_sim's lockstep counters from the bag's last /diagnostics report of it."""
    last = data.sim_diagnostics or {}
    keys = ('steps', 'real_time_factor', 'lockstep_faults', 'lockstep_fault_steps',
            'commands_ignored', 'extra_commands')
    out = {}
    for k in keys:
        v = last.get(k)
        try:
            out[k] = float(v) if k == 'real_time_factor' else int(v)
        except (TypeError, ValueError):
            out[k] = None
    js = data.joint_states
    # the samples in the bag, one per step from step 0 (stamp 0): the recorder missed none,
    # head or tail (a reader that falls behind before its first take loses the head unseen)
    out['recorded_steps'] = int(np.unique(js.stamp_ns).size) if js is not None else 0
    out['first_recorded_stamp_ns'] = int(js.stamp_ns.min()) if js is not None and \
        js.stamp_ns.size else None
    out['ok'] = out['lockstep_faults'] == 0 and out['extra_commands'] == 0 \
        and out['recorded_steps'] >= (out['steps'] or 0) \
        and out['first_recorded_stamp_ns'] == 0 \
        if out['lockstep_faults'] is not None else None
    return out


def current_figures(result, scenario) -> dict:
    """max |current command| and the fraction of commands at a limit, over the RMSE window."""
    from mr_actuator_ros.analysis.alignment import window_mask
    from mr_actuator_ros.control import load_controller_params
    from mr_actuator_ros.model import load_plant_params
    data = result.data
    limits = [c.current_limit_a for c in load_plant_params().arm.clutches]
    i_min = load_controller_params(plant='arm').adaptive.current_min_a
    t_end = max(int(sp.t_ns[-1]) for sp in data.setpoints.values())
    peak, at_limit, total = 0.0, 0, 0
    for k, c in enumerate(CLUTCHES):
        cur = data.currents.get(c)
        if cur is None:
            continue
        v = cur.value[window_mask(cur.t_ns, data.t0_ns, result.settle_s, t_end)]
        if v.size:
            peak = max(peak, float(abs(v).max()))
            at_limit += int(((v >= limits[k] - 1e-6) | (v <= i_min + 1e-9)).sum())
            total += v.size
    return {'max_abs_current_a': peak, 'saturated_fraction': at_limit / total if total else None}


def summary_from_analysis(analysis: dict, scenario, controller: str) -> dict:
    """The offline run's summary keys from a bag analysis (joint 1: the controlled joint)."""
    j1 = analysis['joints']['joint1']
    return {
        'scenario': scenario.name, 'controller': controller, 'rate_hz': scenario.rate_hz,
        'duration_s': analysis['duration_s'], 'rmse_nm': j1['rmse_nm'],
        'rmse_true_nm': j1['rmse_true_nm'], 'settle_s': analysis['settle_s'],
        'rmse_below_band_nm': j1.get('rmse_below_band_nm'),
        'rmse_above_band_nm': j1.get('rmse_above_band_nm'), 'band_hz': j1.get('band_hz'),
        'max_abs_current_a': analysis.get('max_abs_current_a'),
        'saturated_fraction': analysis.get('saturated_fraction'),
        'amplitude_nm': scenario.amplitude_nm,
    }
