"""Slow, obvious pure-NumPy references for the compiled kernels.

Written from docs/model.md, independently of fortran/: loops and numpy.fft
only, no pyfric internals.  Tests compare the kernels with these.
"""

from __future__ import annotations

import numpy as np


def synthesize_numpy(n, rms_height, hurst, theta):
    """Profiles from phases theta (R, n//2) by numpy.fft.irfft (docs/model.md section 2)."""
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


def chain_three_pass(z0, dx, d, v, shear_modulus, viscosity, start=0, passes=3):
    """Kelvin chain swept ``passes`` times around the ring from ``start`` with w = 0.

    Independent of the one-pass argument: it starts from an arbitrary site
    with undeformed material and lets the transient wash out.  Returns the
    totals (F_N, signed sum f*slope, N_cont, sum slope^2 over contact) of
    the last pass and the per-site w, f of that pass.  docs/model.md section 3.
    """
    n = len(z0)
    k = 4.0 * shear_modulus * dx
    if v > 0:
        ratio = viscosity * v / (shear_modulus * dx)  # tau / dt
        decay = np.exp(-1.0 / ratio) if ratio > 0 else 0.0
    else:
        ratio, decay = 0.0, 0.0
    slope = (np.roll(z0, -1) - z0) / dx
    w_state = 0.0
    w = np.zeros(n)
    f = np.zeros(n)
    for p in range(passes):
        fn = fx = nc = s2 = 0.0
        for step in range(n):
            i = (start - 1 - step) % n
            g = d - z0[i]
            wf = w_state * decay
            if g > wf:
                fi = max(k * (g + ratio * (g - w_state)), 0.0)
                w_state = g
                nc += 1
                s2 += slope[i] ** 2
            else:
                fi = 0.0
                w_state = wf
            w[i] = w_state
            f[i] = fi
            fn += fi
            fx += fi * slope[i]
    return dict(fn=fn, fxs=fx, nc=nc, s2=s2, w=w, f=f)


def heated_chain_longdouble(z0, dx, d, v, shear_modulus, viscosity, heat_coef, ambient=False):
    """Heated periodic chain in long double, one (d, v) (docs/model.md sections 3, 4).

    Every step of the model after the float64 slopes in long double: the
    root of xi = phi exp(-xi) (scipy's value refined by Newton on
    xi + ln xi = ln phi), eta = eta0 exp(-xi), tau/dt and the decay factor
    exp(-dt/tau) of each site, and the sweep from the deepest site, a free
    element keeping the decay factor of its last contact ("carried") or
    the ambient one.  Returns F_N and the signed sum f*slope in N.
    """
    from scipy.special import lambertw

    ld = np.longdouble
    n = len(z0)
    slope = (np.roll(z0, -1) - z0) / dx
    i0 = int(np.argmin(z0))
    order = list(range(i0 - 1, -1, -1)) + list(range(n - 1, i0 - 1, -1))
    phi = heat_coef * v**2 * slope**2
    xi = lambertw(phi).real.astype(ld)
    p = phi.astype(ld)
    pos = phi > 0
    for _ in range(3):
        xi[pos] -= xi[pos] / (1 + xi[pos]) * (xi[pos] + np.log(xi[pos]) - np.log(p[pos]))
    ratio = ld(viscosity) * np.exp(-xi) * ld(v) / (ld(shear_modulus) * ld(dx))
    decay = np.where(ratio > ld(1) / 230, np.exp(-1 / ratio), ld(0))
    ratio0 = ld(viscosity) * ld(v) / (ld(shear_modulus) * ld(dx))
    decay0 = np.exp(-1 / ratio0)
    if ambient:
        decay[:] = decay0
    g0 = ld(d) - ld(z0[i0])
    w, ec = (g0, decay[i0]) if g0 > 0 else (ld(0), decay0)
    fn = fx = ld(0)
    for i in order:
        g = ld(d) - ld(z0[i])
        wf = w * ec
        if g > wf:
            f = max(g + ratio[i] * (g - w), ld(0))
            fn += f
            fx += f * ld(slope[i])
            w, ec = g, decay[i]
        else:
            w = wf
    k = ld(4 * shear_modulus * dx)
    return float(k * fn), float(k * fx)
