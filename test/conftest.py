"""Shared fixtures (the ROS ones live in rosutil.py)."""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault('MPLBACKEND', 'Agg')
# pytest-xdist workers (`make test-parallel` runs two) split the ROS domains 1..100 between
# them, so two tests running at once never share a domain; a test picks at random inside its range
_worker = os.environ.get('PYTEST_XDIST_WORKER')
if _worker and 'MR_ARM_DOMAIN_IDS' not in os.environ:
    _n, _i = int(os.environ['PYTEST_XDIST_WORKER_COUNT']), int(_worker.lstrip('gw'))
    _size = 100 // _n
    os.environ['MR_ARM_DOMAIN_IDS'] = f'{1 + _i * _size}-{(_i + 1) * _size}'
from rosutil import ros  # noqa: E402,F401  (fixture)
