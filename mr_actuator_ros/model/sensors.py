"""Sensor models: Hall sensors in the clutch gaps and static load cells. Vectorised over n.

Hall (reads the gap flux density B): ``q_t * round((B + offset + noise) / q_t)`` with white
Gaussian noise (linear Hall IC, A1301-like, plus ADC), a fixed per-clutch zero offset and the
ADC quantum. Load cell (SBO-1K-like, static, on a lever): ``q * round((tau + noise) / q)``.
Noise is drawn from the plant's numpy Generator once per sample, so a seed fixes everything.
"""
from __future__ import annotations

import numpy as np


def quantise(x: np.ndarray, quantum: float) -> np.ndarray:
    """Round to the nearest multiple of ``quantum`` (no-op for quantum 0)."""
    if quantum > 0.0:
        return quantum * np.round(x / quantum)
    return x


class HallSensors:
    """Hall sensors of nc clutches. ``read(b_true (n,nc), rng) -> (n,nc)`` T."""

    def __init__(self, hall_params, offsets_t):
        self.noise_std_t = float(hall_params.noise_std_t)
        self.quantum_t = float(hall_params.quantum_t)
        self.offset_t = np.asarray(offsets_t, dtype=float)

    def read(self, b_true: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        noisy = (b_true + self.offset_t[None, :]
                 + self.noise_std_t * rng.standard_normal(b_true.shape))
        return quantise(noisy, self.quantum_t)

    def noise_std(self) -> np.ndarray:
        """(nc,) std of a reading about its mean (noise and quantisation q/sqrt(12)), T."""
        s = np.sqrt(self.noise_std_t ** 2 + self.quantum_t ** 2 / 12.0)
        return np.full(self.offset_t.shape, s)


class LoadCells:
    """Static load cells measuring joint torques. ``read(tau (n,nj), rng) -> (n,nj)`` N*m."""

    def __init__(self, load_cell_params):
        self.noise_std_nm = float(load_cell_params.noise_std_nm)
        self.quantum_nm = float(load_cell_params.quantum_nm)

    def read(self, tau: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return quantise(tau + self.noise_std_nm * rng.standard_normal(tau.shape), self.quantum_nm)

    def noise_std(self) -> float:
        return float(np.sqrt(self.noise_std_nm ** 2 + self.quantum_nm ** 2 / 12.0))
