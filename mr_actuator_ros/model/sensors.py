"""Sensor models: Hall sensors in the clutch gaps and static load cells. Vectorised over n.

Hall (reads the gap flux density B): ``q_t * round((B + offset + noise) / q_t)`` with white
Gaussian noise (linear Hall IC, A1301-like, plus ADC), a fixed per-clutch zero offset and the
ADC quantum. Load cell (SBO-1K-like, static, on a lever): ``q * round((tau + noise) / q)``.
The plant draws the standard normal deviates from its generator(s) once per sample, so a seed
fixes everything.
"""
from __future__ import annotations

import numpy as np

from ..jit import njit


@njit(cache=True, inline='always')
def _quantised(x, quantum):
    """``x`` rounded to the nearest multiple of ``quantum`` (half to even, as np.round; no-op
    for quantum 0)."""
    if quantum > 0.0:
        return quantum * np.round(x / quantum)
    return x


@njit(cache=True)
def hall_kernel(b_true, offset, std, z, quantum, out):
    """Hall readings (n,nc) into ``out``: ``quantum * round((b + offset + std * z) / quantum)``
    with ``offset`` (n,nc) and ``std`` (n,1) per lane; numpy's order of operations, no
    fastmath (the readings are the same bits as the vectorised expression's)."""
    n, nc = b_true.shape
    for p in range(n):
        s = std[p, 0]
        for c in range(nc):
            out[p, c] = _quantised(b_true[p, c] + offset[p, c] + s * z[p, c], quantum)


@njit(cache=True)
def load_cell_kernel(tau, std, z, quantum, out):
    """Load-cell readings (n,nj) into ``out``: the same of ``tau + std * z``, ``std`` (n,1)."""
    n, nj = tau.shape
    for p in range(n):
        s = std[p, 0]
        for j in range(nj):
            out[p, j] = _quantised(tau[p, j] + s * z[p, j], quantum)


@njit(cache=True)
def sense(b_true, tau, sensing):
    """Both sensors of one sample (the plant's, one kernel call): ``sensing`` is the tuple
    (hall offset (n,nc), hall std (n,1), hall quantum, Hall deviates (n,nc), Hall readings out
    (n,nc), load-cell std (n,1), load-cell quantum, load-cell deviates (n,nj), readings out)."""
    h_off, h_std, h_q, zh, h_out, l_std, l_q, zl, l_out = sensing
    hall_kernel(b_true, h_off, h_std, zh, h_q, h_out)
    load_cell_kernel(tau, l_std, zl, l_q, l_out)


def _per_lane(std, n: int) -> np.ndarray:
    """A noise std (float, (n,) or (n,1)) as the kernels' contiguous (n,1) column."""
    return np.ascontiguousarray(np.broadcast_to(np.reshape(std, (-1, 1)), (n, 1)), dtype=float)


class HallSensors:
    """Hall sensors of nc clutches on n lanes: noise std ``noise_std_t`` (T, (n,1) per lane or
    a float), ADC quantum ``quantum_t`` (T), offsets ``offsets_t`` ((n,nc) or (nc,), T).
    ``read(b_true (n,nc), z (n,nc) standard normal deviates) -> (n,nc)`` T."""

    def __init__(self, noise_std_t, quantum_t: float, offsets_t):
        self.noise_std_t = np.asarray(noise_std_t, dtype=float)
        self.quantum_t = float(quantum_t)
        self.offset_t = np.asarray(offsets_t, dtype=float)

    def read(self, b_true: np.ndarray, z: np.ndarray) -> np.ndarray:
        b = np.ascontiguousarray(np.atleast_2d(b_true), dtype=float)
        out = np.empty(b.shape)
        hall_kernel(b, np.ascontiguousarray(np.broadcast_to(self.offset_t, b.shape)),
                    _per_lane(self.noise_std_t, b.shape[0]),
                    np.ascontiguousarray(np.broadcast_to(z, b.shape), dtype=float),
                    self.quantum_t, out)
        return out.reshape(np.shape(b_true))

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
        t = np.ascontiguousarray(np.atleast_2d(tau), dtype=float)
        out = np.empty(t.shape)
        load_cell_kernel(t, _per_lane(self.noise_std_nm, t.shape[0]),
                         np.ascontiguousarray(np.broadcast_to(z, t.shape), dtype=float),
                         self.quantum_nm, out)
        return out.reshape(np.shape(tau))

    def noise_std(self, lane: int = 0) -> float:
        s = np.ravel(self.noise_std_nm)[lane if self.noise_std_nm.ndim else 0]
        return float(np.sqrt(s ** 2 + self.quantum_nm ** 2 / 12.0))
