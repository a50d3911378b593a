"""analysis.metrics.band_rms: the tracking error split at a frequency, exactly (Parseval)."""
import numpy as np
import pytest

from mr_actuator_ros.analysis.metrics import band_rms


def test_two_tones_land_in_their_bands():
    t = np.arange(0.0, 4.0, 1e-3)
    e = 0.1 * np.sin(2 * np.pi * 1.0 * t) + 0.2 * np.sin(2 * np.pi * 88.0 * t)
    low, high = band_rms(t, e, 20.0)
    assert low == pytest.approx(0.1 / np.sqrt(2), rel=1e-6)
    assert high == pytest.approx(0.2 / np.sqrt(2), rel=1e-6)


def test_squares_add_up_to_the_total_on_irregular_samples():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.8e-3, 1.2e-3, 5000))     # jittered stamps, as over ROS
    e = rng.normal(0.0, 0.3, t.size) + 0.5              # noise and an offset (DC: low band)
    low, high = band_rms(t, e, 20.0)
    grid = np.arange(t[0], t[-1], np.median(np.diff(t)))
    total = np.sqrt(np.mean(np.interp(grid, t, e) ** 2))
    assert low ** 2 + high ** 2 == pytest.approx(total ** 2, rel=1e-9)
    assert low > 0.5 and high > 0.1


def test_unsorted_and_duplicate_stamps_are_handled_and_bad_input_named():
    t = np.array([0.0, 0.002, 0.001, 0.001, 0.003, 0.004, 0.005, 0.006, 0.007, 0.008])
    low, high = band_rms(t, np.ones_like(t), 20.0)
    assert low == pytest.approx(1.0) and high == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match='cutoff_hz'):
        band_rms(np.arange(10) * 1e-3, np.zeros(10), 0.0)
    with pytest.raises(ValueError, match='8 finite'):
        band_rms(np.arange(5) * 1e-3, np.zeros(5), 20.0)
