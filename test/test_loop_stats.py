"""LoopStats: interval and whole-run timing figures from known tick sequences."""
import numpy as np

from mr_actuator_ros.loop_stats import LoopStats


def test_regular_loop_and_one_late_tick():
    s = LoopStats()
    t = 0.0
    for k in range(1000):
        t += 0.002 if k == 500 else 0.001
        s.tick(t, sample_age_s=0.0003, saturated=k < 100)
    out = s.summary()
    assert abs(out['period_p50_s'] - 0.001) < 1e-12
    assert abs(out['period_max_s'] - 0.002) < 1e-12
    assert 999 / 1.001 * 0.999 < out['rate_hz'] < 1000.0
    assert abs(out['saturated_fraction'] - 0.1) < 1e-12
    assert abs(out['age_p50_s'] - 0.0003) < 1e-12
    # whole run, from the histogram: within one 5 us bin, conservative (upper edge)
    assert 0.001 <= out['total_period_p50_s'] <= 0.001 + 5e-6 + 1e-12
    assert out['total_ticks'] == 1000


def test_whole_run_accumulates_across_intervals():
    s = LoopStats()
    t = 0.0
    rng = np.random.default_rng(0)
    for interval in range(3):
        for _ in range(1000):
            t += 0.001 + (0.004 if interval == 1 and rng.random() < 0.05 else 0.0)
            s.tick(t, 0.0001)
        out = s.summary()
    assert out['total_ticks'] == 3000
    assert out['total_period_p99_s'] > 0.004          # the late ticks of interval 1 show up
    assert out['period_p99_s'] < 0.0011               # but not in the last interval
    assert out['total_period_max_s'] >= 0.005 - 1e-12
