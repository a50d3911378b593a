"""Starting the package's installed executables as separate processes on a ROS domain of their own.

Used by ``mr_arm experiment`` (over ROS), the ROS tests and the benchmarks. No rclpy here: the
processes are the executables ``ros2 run mr_actuator_ros <exe>`` would start, found through the
ament index (``<prefix>/lib/mr_actuator_ros/<exe>``). Every process gets
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and the set's ``ROS_DOMAIN_ID``, runs in its own
session, and is ended by its pid when the set closes (SIGINT, then SIGKILL after a grace period).
"""
from __future__ import annotations

import os
import random
import signal
import subprocess
import time
from pathlib import Path

PACKAGE = 'mr_actuator_ros'


def executable(name: str) -> Path:
    """Path of an installed executable, where ``ros2 run`` looks for it."""
    from ament_index_python.packages import get_package_prefix  # pure Python, no rclpy

    path = Path(get_package_prefix(PACKAGE)) / 'lib' / PACKAGE / name
    if not path.exists():
        raise FileNotFoundError(f'{path}: not installed (run `make build` / colcon build)')
    return path


def pick_domain_id() -> int:
    """A ROS domain id for one run: random in 1..100 so concurrent runs rarely meet (they also
    stay on localhost), or in ``MR_ARM_DOMAIN_IDS`` (``"LO-HI"``, inclusive) where concurrent
    runners split the range between them (the test suite's workers do)."""
    lo, hi = 1, 100
    spec = os.environ.get('MR_ARM_DOMAIN_IDS')
    if spec:
        try:
            lo, hi = (int(v) for v in spec.split('-'))
        except ValueError:
            raise ValueError(
                f'MR_ARM_DOMAIN_IDS={spec!r}: expected "LO-HI", e.g. "1-50"') from None
        if not 0 <= lo <= hi <= 232:
            raise ValueError(f'MR_ARM_DOMAIN_IDS={spec!r}: outside 0..232 (Fast DDS ports)')
    return random.SystemRandom().randint(lo, hi)


def ros_env(domain_id: int, extra: dict | None = None) -> dict:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1', RCUTILS_COLORIZED_OUTPUT='0')
    env.pop('ROS_LOCALHOST_ONLY', None)
    if 'FASTRTPS_DEFAULT_PROFILES_FILE' not in env:
        profiles = fastdds_profiles()
        if profiles is not None:
            env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(profiles)
    env.update(extra or {})
    return env


def fastdds_profiles() -> Path | None:
    """The package's Fast DDS profiles (config/fastdds_profiles.xml: writer heartbeat period),
    installed under share/, else the source tree's; None if neither exists."""
    try:
        from ament_index_python.packages import get_package_share_directory
        path = Path(get_package_share_directory(PACKAGE)) / 'config' / 'fastdds_profiles.xml'
        if path.exists():
            return path
    except Exception:  # noqa: BLE001 - not installed: fall back to the source tree
        pass
    path = Path(__file__).resolve().parents[2] / 'config' / 'fastdds_profiles.xml'
    return path if path.exists() else None


def ros_args(params: dict | None = None, params_file: str | None = None,
             name: str | None = None) -> list[str]:
    args = ['--ros-args']
    if name:
        args += ['-r', f'__node:={name}']
    if params_file:
        args += ['--params-file', str(params_file)]
    for key, value in (params or {}).items():
        if isinstance(value, bool):
            value = 'true' if value else 'false'
        elif isinstance(value, (list, tuple)):
            value = '[' + ','.join(f"'{v}'" if isinstance(v, str) else str(v) for v in value) + ']'
        args += ['-p', f'{key}:={value}']
    return args if len(args) > 1 else []


class ProcessSet:
    """A set of started processes sharing one ROS domain; a context manager that ends them all."""

    def __init__(self, domain_id: int | None = None, log_dir: str | os.PathLike | None = None,
                 env: dict | None = None):
        self.domain_id = pick_domain_id() if domain_id is None else domain_id
        self.env = ros_env(self.domain_id, env)
        self.log_dir = Path(log_dir) if log_dir else None
        if self.log_dir:
            self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs: dict[str, subprocess.Popen] = {}
        self._logs = []

    def start(self, exe: str, *args: str, params: dict | None = None, key: str | None = None,
              python_module: str | None = None, node_name: str | None = None,
              nice: int = 0) -> subprocess.Popen:
        """Start an installed executable (or ``python -m module`` when given) with ROS args;
        ``node_name`` remaps the node's name (its parameters then sit under that name);
        ``nice`` > 0 lowers its CPU priority (a process off the loop's critical path)."""
        key = key or exe
        if key in self.procs and self.alive(key):
            raise ValueError(f'{key}: already running in this set')
        cmd = ([os.environ.get('PYTHON', 'python3'), '-m', python_module] if python_module
               else [str(executable(exe))])
        cmd += list(args) + ros_args(params, name=node_name)
        if self.log_dir:
            out = open(self.log_dir / f'{key}.log', 'wb')  # noqa: SIM115 - closed in close()
            self._logs.append(out)
        else:
            out = subprocess.DEVNULL
        proc = subprocess.Popen(cmd, env=self.env, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True,
                                preexec_fn=(lambda: os.nice(nice)) if nice > 0 else None)
        self.procs[key] = proc
        return proc

    def send_signal(self, key: str, sig: int = signal.SIGINT):
        proc = self.procs[key]
        if proc.poll() is None:
            os.kill(proc.pid, sig)

    def stop(self, key: str, sig: int = signal.SIGINT, timeout_s: float = 10.0) -> int:
        """Send ``sig`` to the process by its pid, wait, SIGKILL after ``timeout_s``."""
        proc = self.procs[key]
        if proc.poll() is None:
            os.kill(proc.pid, sig)
            try:
                proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait()
        return proc.returncode

    def alive(self, key: str) -> bool:
        return self.procs[key].poll() is None

    def close(self):
        for key in list(self.procs)[::-1]:
            try:
                self.stop(key, timeout_s=5.0)
            except ProcessLookupError:
                pass
        for f in self._logs:
            f.close()
        self._logs.clear()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def log_until(path: str | os.PathLike, epoch_s: float) -> str:
    """A process log's lines stamped (``[LEVEL] [epoch]``) no later than ``epoch_s``, and the
    unstamped ones: what a set's shutdown logs afterwards is not the run's."""
    import re
    stamp = re.compile(r'\[\w+\] \[(\d+\.\d+)\]')
    out = []
    for line in Path(path).read_text().splitlines():
        m = stamp.match(line)
        if m is None or float(m.group(1)) <= epoch_s:
            out.append(line)
    return '\n'.join(out)


def wait_until(predicate, timeout_s: float, poll_s: float = 0.05) -> bool:
    """Poll ``predicate()`` until true or ``timeout_s`` passes; return its last value."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(poll_s)
    return bool(predicate())
