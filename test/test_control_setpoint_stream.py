"""SetpointStream: jittery arrivals of a smooth stream come out smooth at the tick times; steps
and one-off setpoints are held as they are."""
import math

import numpy as np

from mr_actuator_ros.control.setpoint_stream import SetpointStream

F_HZ, AMP_NM = 5.0, 6.0
TICKS = np.arange(1, 2000) * 1e-3 + 0.0004        # the timer's phase vs the stream's


def _feed(take):
    """Samples published every 1 ms arrive 0.1-0.8 ms later (so ticks slip); at each tick,
    ``take(stream, t)`` is what the tick sees. Returns the derivative seen and the true one."""
    s = SetpointStream(1)
    rng = np.random.default_rng(1)
    k_pub, out = 0, []
    for t in TICKS:
        while (t_arr := k_pub * 1e-3 + rng.uniform(1e-4, 8e-4)) <= t:
            s.receive(0, AMP_NM * math.sin(2 * math.pi * F_HZ * k_pub * 1e-3), t_arr)
            k_pub += 1
        out.append(take(s, t))
    d = np.diff(np.array(out[10:])) / 1e-3
    d_true = AMP_NM * 2 * math.pi * F_HZ * np.cos(2 * math.pi * F_HZ * TICKS[10:-1])
    return float(np.sqrt(np.mean((d - d_true) ** 2)))


def test_slipping_stream_is_resampled_at_tick_times():
    rms = _feed(lambda s, t: s.sample(0, t))
    rms_held = _feed(lambda s, t: s.v[0][2])             # the newest sample as it is
    # what it avoids: holding the newest sample gives 0 / 2x slips of the derivative the
    # prefilter sees (rms ~ its amplitude); resampled, only the arrival jitter is left
    assert rms_held > 0.4 * AMP_NM * 2 * math.pi * F_HZ
    assert rms < 0.5 * rms_held, (rms, rms_held)


def test_steps_and_single_setpoints_are_held():
    s = SetpointStream(2)
    s.receive(0, 2.0, 1.0)                 # ros2 topic pub --once
    assert s.sample(0, 1.5) == 2.0
    for k in range(5):
        s.receive(1, 1.0, 0.001 * k)
    s.receive(1, 3.0, 0.005)               # a step in a stream: held, the prefilter smooths it
    assert s.sample(1, 0.0059) == 3.0
    s.receive(0, 2.5, 3.0)                 # two samples far apart: not a stream
    assert s.sample(0, 3.001) == 2.5


def test_a_skipped_sample_is_not_a_jump():
    s = SetpointStream(1)
    for k in range(6):                     # a ramp at 100 N*m/s, 1 kHz
        s.receive(0, 0.1 * k, 0.001 * k)
    s.receive(0, 0.1 * 7, 0.007)           # sample 6 never came
    assert s.count[0] >= 3                 # still a stream: extrapolated at the next tick
    assert abs(s.sample(0, 0.0075) - 0.75) < 0.05
