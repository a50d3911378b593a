"""The loop's timing, for both modes, as plain Python (no rclpy): the nodes call it.

- ``lockstep``: simulated time. arm_sim's step barrier (which command answers which step, the
  lockstep timeout and its joint-level fault) and the controller's sample-set barrier (a control
  sample once every input of a step is in, stamped setpoints included).
- ``wallclock``: realtime mode. Steps due on the wall clock (catch-up), the command latch, the
  stamps of a burst of samples and the stale-input hold.
"""
from .lockstep import SampleSetBarrier, StepBarrier, step_stamp_ns, paused_s
from .wallclock import CatchUp, CommandLatch, StaleHold, burst_stamps_ns

__all__ = ['CatchUp', 'CommandLatch', 'SampleSetBarrier', 'StaleHold', 'StepBarrier',
           'burst_stamps_ns', 'step_stamp_ns', 'paused_s']
