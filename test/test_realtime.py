"""realtime.fifo_threads: SCHED_FIFO for every thread of a process, refused values named."""
import os
import subprocess
import sys

import pytest

from mr_actuator_ros.realtime import current_policy, fifo_threads


@pytest.mark.parametrize('bad', [-1, 100, 1.5, True, 'high'])
def test_bad_priority_is_refused_with_its_name(bad):
    with pytest.raises(ValueError, match='thread_priority'):
        fifo_threads(bad)


def test_zero_leaves_the_scheduling_alone():
    before = current_policy()
    assert fifo_threads(0) == (False, 'SCHED_OTHER (thread_priority 0)')
    assert current_policy() == before


CHILD = """
import os, threading, time
from mr_actuator_ros.realtime import fifo_threads
stop = threading.Event()
t = threading.Thread(target=stop.wait); t.start()
ok, text = fifo_threads(7)
pols = {tid: (os.sched_getscheduler(int(tid)), os.sched_getparam(int(tid)).sched_priority)
        for tid in os.listdir('/proc/self/task')}
stop.set(); t.join()
print(ok, text, sorted(set(pols.values())), len(pols))
"""


def test_every_thread_of_the_process_gets_the_priority():
    """In a child process (the test process itself stays time-shared): the main thread and a
    thread started before the call both run SCHED_FIFO 7 where the OS permits it (root), else
    the refusal is reported, not raised."""
    out = subprocess.run([sys.executable, '-c', CHILD], capture_output=True, text=True, timeout=60,
                         env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(__file__))
                                  + os.pathsep + os.environ.get('PYTHONPATH', '')))
    assert out.returncode == 0, out.stderr
    ok, rest = out.stdout.split(' ', 1)
    if os.geteuid() == 0:
        assert ok == 'True' and rest.startswith('SCHED_FIFO 7'), out.stdout
        assert f'[({os.SCHED_FIFO}, 7)] 2' in rest, out.stdout
    else:
        assert ok == 'False' and 'refused' in rest, out.stdout
