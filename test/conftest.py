"""Shared fixtures (the ROS ones live in rosutil.py), and the check that nothing a test started
outlives it."""
import os
import signal
import sys
import uuid
from pathlib import Path

import pytest

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault('MPLBACKEND', 'Agg')
# pytest-xdist workers (`make test` runs two) split the ROS domains 1..100 between them, so two
# tests running at once never share a domain; a test picks at random inside its range
_worker = os.environ.get('PYTEST_XDIST_WORKER')
if _worker and 'MR_ARM_DOMAIN_IDS' not in os.environ:
    _n, _i = int(os.environ['PYTEST_XDIST_WORKER_COUNT']), int(_worker.lstrip('gw'))
    _size = 100 // _n
    os.environ['MR_ARM_DOMAIN_IDS'] = f'{1 + _i * _size}-{(_i + 1) * _size}'
from rosutil import ros  # noqa: E402,F401  (fixture)

# Every process a test starts (ProcessSet, run_over_ros, a Popen of its own) inherits the
# environment, so a token set there marks it; after the test, any process still carrying the
# token outlived it: it is killed and the test fails. A module's token covers the processes its
# module-scoped fixtures share between tests.
TEST_TOKEN, MODULE_TOKEN = 'MR_ARM_TEST_TOKEN', 'MR_ARM_TEST_MODULE_TOKEN'
# multiprocessing's resource tracker and fork server serve the test process itself for the rest
# of the session (dask's LocalCluster starts them once): not a node or worker a test started
SESSION_HELPERS = ('multiprocessing.resource_tracker', 'multiprocessing.forkserver')


def _carriers(var: str, token: str) -> list[tuple[int, str]]:
    """(pid, command line) of the processes whose environment holds ``var=token``."""
    needle = f'{var}={token}'.encode() + b'\0'
    out = []
    for d in Path('/proc').iterdir():
        if not d.name.isdigit() or int(d.name) == os.getpid():
            continue
        try:
            if needle in (d / 'environ').read_bytes() + b'\0':
                cmd = (d / 'cmdline').read_bytes().replace(b'\0', b' ').decode(errors='replace')
                if not any(h in cmd for h in SESSION_HELPERS):
                    out.append((int(d.name), cmd.strip()))
        except OSError:                 # gone meanwhile, or not ours to read
            continue
    return out


def _check_nothing_left(var: str, token: str, what: str):
    left = _carriers(var, token)
    for pid, _ in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    if left:
        pytest.fail(f'{what} left {len(left)} process(es) running (now killed): '
                    + '; '.join(f'{pid} {cmd[:160]}' for pid, cmd in left), pytrace=False)


def _tagged(var: str, what: str):
    """Mark what starts meanwhile with a fresh token in ``var``; afterwards, fail if any of it
    still runs."""
    token = uuid.uuid4().hex
    os.environ[var] = token
    yield
    os.environ.pop(var, None)
    _check_nothing_left(var, token, what)


@pytest.fixture(autouse=True, scope='module')
def _nothing_outlives_the_module():
    yield from _tagged(MODULE_TOKEN, 'the module')


@pytest.fixture(autouse=True)
def _nothing_outlives_the_test():
    yield from _tagged(TEST_TOKEN, 'the test')
