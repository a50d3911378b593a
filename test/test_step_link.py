"""arm_composed's StepLink (nodes/common.py): the step's samples and command handed between
arm_sim and torque_controller by a call. Each hand-over runs once, in order, from one loop (a
command that completes a step publishes the next step's samples: no recursion), and a long run
gives the executor its turn every ``max_run`` hand-overs, then resumes where it stopped."""
import sys

from mr_actuator_ros.nodes.common import StepLink


class _Executor:
    def __init__(self):
        self.tasks = []

    def create_task(self, fn):
        self.tasks.append(fn)


class _Node:
    def __init__(self):
        self.executor = _Executor()


def _pair(link: StepLink, steps: int, log: list):
    """A simulator and a controller in lockstep: sample k -> command k -> sample k+1 ..."""
    def controller(raw: bytes):
        log.append(('ctl', raw))
        link.to_simulator(b'cmd' + raw[6:])

    def simulator(raw: bytes):
        log.append(('sim', raw))
        k = int(raw[3:]) + 1
        if k < steps:
            link.to_controller(b'sample%d' % k)
    link.to_controller_cb, link.to_simulator_cb = controller, simulator


def test_a_whole_run_of_hand_overs_goes_in_order_without_recursion():
    link, log = StepLink(max_run=10 ** 9), []
    link.node = _Node()
    steps = 5 * sys.getrecursionlimit()     # recursion would overflow long before the end
    _pair(link, steps, log)
    link.to_controller(b'sample0')
    assert len(log) == 2 * steps
    assert log[:4] == [('ctl', b'sample0'), ('sim', b'cmd0'), ('ctl', b'sample1'),
                       ('sim', b'cmd1')]
    assert log[-1] == ('sim', b'cmd%d' % (steps - 1))
    assert link.node.executor.tasks == []


def test_a_long_run_yields_to_the_executor_and_resumes_where_it_stopped():
    whole, log = [], []
    link = StepLink(max_run=10 ** 9)
    link.node = _Node()
    _pair(link, 10, whole)
    link.to_controller(b'sample0')
    link = StepLink(max_run=7)
    link.node = _Node()
    _pair(link, 10, log)
    link.to_controller(b'sample0')
    assert log == whole[:7]                  # then the executor's turn
    tasks = link.node.executor.tasks
    assert len(tasks) == 1
    while tasks:
        tasks.pop(0)()
    assert log == whole                      # the same hand-overs, in the same order


def test_a_hand_over_from_elsewhere_waits_for_those_before_it():
    link, log = StepLink(max_run=3), []
    link.node = _Node()
    _pair(link, 10, log)
    link.to_controller(b'sample0')
    assert log[-1] == ('ctl', b'sample1')    # ('sim', b'cmd1') is next, once resumed
    link.to_simulator(b'cmd9')               # e.g. a command from a setpoint's callback
    # first what was waiting, then it, then what the waiting one handed over
    assert log[3:6] == [('sim', b'cmd1'), ('sim', b'cmd9'), ('ctl', b'sample2')]
    while link.node.executor.tasks:
        link.node.executor.tasks.pop(0)()
    assert log[-1] == ('sim', b'cmd9') and len(log) == 2 * 10 + 1
