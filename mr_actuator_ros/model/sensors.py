"""Sensor models: Hall sensors in the clutch gaps and static load cells. Vectorised over n.

Hall (reads the gap flux density B): ``q_t * round((B + offset + noise) / q_t)`` with white
Gaussian noise (linear Hall IC, A1301-like, plus ADC), a fixed per-clutch zero offset and the
ADC quantum. Load cell (SBO-1K-like, static, on a lever): ``q * round((tau + noise) / q)``.
The plant draws the standard normal deviates from its generator(s) once per sample, so a seed
fixes everything.
"""
from __future__ import annotations

import numpy as np


def quantise(x: np.ndarray, quantum: float) -> np.ndarray:
    """Round to the nearest multiple of ``quantum`` (no-op for quantum 0)."""
    if quantum > 0.0:
        return quantum * np.round(x / quantum)
    return x


class HallSensors:
    """Hall sensors of nc clutches on n lanes: noise std ``noise_std_t`` (T, (n,1) per lane or
    a float), ADC quantum ``quantum_t`` (T), offsets ``offsets_t`` ((n,nc) or (nc,), T).
    ``read(b_true (n,nc), z (n,nc) standard normal deviates) -> (n,nc)`` T."""

    def __init__(self, noise_std_t, quantum_t: float, offsets_t):
        self.noise_std_t = np.asarray(noise_std_t, dtype=float)
        self.quantum_t = float(quantum_t)
        self.offset_t = np.asarray(offsets_t, dtype=float)

    def read(self, b_true: np.ndarray, z: np.ndarray) -> np.ndarray:
        return quantise(b_true + self.offset_t + self.noise_std_t * z, self.quantum_t)

    def noise_std(self, lane: int = 0) -> np.ndarray:
        """(nc,) std of a reading of ``lane`` about its mean (noise and quantisation q/sqrt(12)),
        T."""
        s = np.sqrt(np.ravel(self.noise_std_t)[lane if self.noise_std_t.ndim else 0] ** 2
                    + self.quantum_t ** 2 / 12.0)
        return np.full(self.offset_t.shape[-1], s)


class LoadCells:
    """Static load cells measuring joint torques on n lanes: noise std ``noise_std_nm`` (N*m,
    (n,1) per lane or a float), quantum ``quantum_nm`` (N*m).
    ``read(tau (n,nj), z (n,nj) standard normal deviates) -> (n,nj)`` N*m."""

    def __init__(self, noise_std_nm, quantum_nm: float):
        self.noise_std_nm = np.asarray(noise_std_nm, dtype=float)
        self.quantum_nm = float(quantum_nm)

    def read(self, tau: np.ndarray, z: np.ndarray) -> np.ndarray:
        return quantise(tau + self.noise_std_nm * z, self.quantum_nm)

    def noise_std(self, lane: int = 0) -> float:
        s = np.ravel(self.noise_std_nm)[lane if self.noise_std_nm.ndim else 0]
        return float(np.sqrt(s ** 2 + self.quantum_nm ** 2 / 12.0))
