"""Slow, obvious pure-NumPy references for the compiled kernels.

Written from MODEL.md, independently of fortran/: loops and numpy.fft
only, no pyfric internals.  Tests compare the kernels with these.
"""

from __future__ import annotations

import numpy as np


def synthesize_numpy(n, rms_height, hurst, theta):
    """Profiles from phases theta (R, n//2) by numpy.fft.irfft (MODEL.md section 2)."""
    theta = np.atleast_2d(theta)
    m = n // 2
    k = np.arange(1, m + 1, dtype=float)
    amp = k ** (-(hurst + 0.5))
    spec = np.zeros((theta.shape[0], n // 2 + 1), dtype=complex)
    spec[:, 1:] = amp * np.exp(1j * theta)
    if n % 2 == 0:
        # Nyquist coefficient: real, random sign.
        spec[:, m] = np.where(np.cos(theta[:, m - 1]) >= 0, amp[m - 1], -amp[m - 1])
    z = np.fft.irfft(spec, n=n, axis=-1)
    z -= z.mean(axis=-1, keepdims=True)
    rms = np.sqrt(np.mean(z**2, axis=-1, keepdims=True))
    return z * (rms_height / rms)
