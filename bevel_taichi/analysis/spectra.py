"""The amplitude spectrum of a sampled series, in orders of the mesh
frequency: one convention for the point page, the representative points,
the spectrum map and the report (pure numpy)."""

from __future__ import annotations

import numpy as np

__all__ = ["amplitude_spectrum"]


def amplitude_spectrum(x: np.ndarray, dt: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """(order, amplitude): the single-sided amplitude spectrum of ``x``
    (uniform samples ``dt`` apart, mean removed) under a periodic Hann window
    w_n = (1 - cos(2πn/N))/2, scaled by 2/sum(w) so that a sinusoid on a bin
    reads its amplitude; frequency as order, in multiples of the mesh
    frequency ω/2π. Over a window of whole periods a harmonic of ω falls on a
    bin and spreads to its two neighbours only; the window keeps the leakage
    of subharmonic, quasi-periodic and chaotic content from hiding the floor.
    The report uses this same function for a trajectory without a spectrum.
    A 2-d ``x`` holds one series per row (the spectrum map): the spectrum
    of each row."""
    x = np.asarray(x, float)
    n = x.shape[-1]
    window = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)
    amplitude = 2.0 * np.abs(np.fft.rfft((x - x.mean(axis=-1, keepdims=True)) * window, axis=-1)) / window.sum()
    order = np.fft.rfftfreq(n, dt) / (omega / (2 * np.pi))
    return order, amplitude
