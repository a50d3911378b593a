"""SetpointStream: jittery arrivals of a smooth stream come out smooth at the tick times; steps
and one-off setpoints are held as they are."""
import math

import numpy as np

from mr_actuator_ros.control.setpoint_stream import SetpointStream


def test_slipping_stream_is_resampled_at_tick_times():
    f, amp = 5.0, 6.0
    s = SetpointStream(1)
    rng = np.random.default_rng(1)
    ticks = np.arange(1, 2000) * 1e-3 + 0.0004        # the timer's phase vs the stream's
    k_pub = 0
    out = []
    for t in ticks:
        # samples published every 1 ms, arriving 0.1-0.8 ms later (jitter makes ticks slip)
        while True:
            t_pub = k_pub * 1e-3
            t_arr = t_pub + rng.uniform(1e-4, 8e-4)
            if t_arr > t:
                break
            s.receive(0, amp * math.sin(2 * math.pi * f * t_pub), t_arr)
            k_pub += 1
        out.append(s.sample(0, t))
    out = np.array(out[10:])
    d = np.diff(out) / 1e-3
    d_true = amp * 2 * math.pi * f * np.cos(2 * math.pi * f * ticks[10:-1])
    rms = float(np.sqrt(np.mean((d - d_true) ** 2)))
    held = SetpointStream(1)
    raw = []
    k_pub = 0
    rng = np.random.default_rng(1)
    for t in ticks:
        while True:
            t_pub = k_pub * 1e-3
            t_arr = t_pub + rng.uniform(1e-4, 8e-4)
            if t_arr > t:
                break
            held.receive(0, amp * math.sin(2 * math.pi * f * t_pub), t_arr)
            k_pub += 1
        raw.append(held.v[0][2])
    d_raw = np.diff(np.array(raw[10:])) / 1e-3
    rms_raw = float(np.sqrt(np.mean((d_raw - d_true) ** 2)))
    # what it avoids: holding the newest sample gives 0 / 2x slips of the derivative the
    # prefilter sees (rms ~ its amplitude); resampled, only the arrival jitter is left
    assert rms_raw > 0.4 * amp * 2 * math.pi * f
    assert rms < 0.5 * rms_raw, (rms, rms_raw)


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
