"""Slow, obvious pure-NumPy references for the compiled kernels.

Written from docs/model.md, independently of fortran/: loops and numpy.fft
only, no pyfric internals (the Lambert W of the heated chain is scipy's).
Tests compare the kernels with these.
"""

from __future__ import annotations

import numpy as np
from scipy.special import lambertw


def phases_numpy(n, realizations, root, first_realization=0):
    """Phases (R, n//2) as docs/model.md section 2 defines them, with numpy alone.

    Realization r draws ``uniform(0, 2 pi, n//2)`` from a ``Generator``
    on ``PCG64`` seeded by child r of the SeedSequence ``root``.  The
    children are numpy's own ``spawn`` of a fresh copy of the root (so the
    root is not mutated); indices too large to spawn up to are made as
    spawn documents them, the root's spawn key extended by r.
    """
    def fresh():
        return np.random.SeedSequence(root.entropy, spawn_key=root.spawn_key,
                                      pool_size=root.pool_size)

    last = first_realization + realizations
    if last <= 4096:
        children = fresh().spawn(last)[first_realization:]
    else:
        children = [np.random.SeedSequence(root.entropy, spawn_key=(*root.spawn_key, r),
                                           pool_size=root.pool_size)
                    for r in range(first_realization, last)]
    return np.array([np.random.Generator(np.random.PCG64(c)).uniform(0.0, 2.0 * np.pi, n // 2)
                     for c in children]).reshape(realizations, n // 2)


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


def chain_from_rest(profiles, dx, indentation, velocity, shear_modulus, viscosity, *,
                    alpha=0.0, conductivity=np.inf, heating="carried", start=0,
                    max_passes=20):
    """Kelvin chain swept around the ring from rest until its state repeats.

    docs/model.md sections 3 and 4, written without the one-pass argument:
    the sweep starts at an arbitrary site ``start`` (the material arriving
    there undeformed and never in contact, hence at the ambient viscosity)
    and goes round the ring, site start-1, start-2, ... with wrap-around,
    ending on ``start``, pass after pass, until the state leaving ``start``
    equals the state that entered the pass, bit for bit: that pass is then
    the periodic steady state, whatever the number of passes it took.  No
    pass count is assumed; RuntimeError after ``max_passes``.  (A contact
    sets the whole state, w = g and e, exactly, so the pass after one in
    which every lane touched repeats it, however slowly the material
    relaxes in between; the loop checks rather than relies on that.)

    Per site i, with the state (w, e) of the material arriving from i+1
    (w the compression, e the decay factor of its free relaxation):

    - forward slope s = (z0[i+1] - z0[i])/dx; with heating,
      phi = 2 alpha eta0 v0^2 s^2 / lambda, xi = W(phi) (scipy's principal
      Lambert W), eta_i = eta0 exp(-xi), else eta_i = eta0;
      tau_i = eta_i/G, dt = dx/v0;
    - free step (eq 18): wf = w e;
    - contact if g = d - z0[i] > wf: w = g, force (eq 13)
      k (g + (tau_i/dt)(g - w_arriving)), clipped at 0, k = 4 G dx;
      e becomes exp(-dt/tau_i) (heating="carried": the material keeps the
      viscosity of its last contact) or stays exp(-dt/tau0)
      (heating="ambient": free relaxation at eta0);
    - otherwise free: w = wf, force 0.

    v0 = 0 is the elastic limit (e = 0, no damper).  Without heating (alpha
    = 0 or lambda = inf) both modes are the isothermal chain.

    Every (profile, indentation, velocity) is a lane; the lanes are swept
    together, one NumPy vector per site (they never interact).

    Parameters
    ----------
    profiles : array_like (R, n) or (n,)
        Rigid heights z0 in m, each a ring of n sites.
    dx : float
        Site spacing in m.
    indentation, velocity : array_like (nd,), (nv,)
        d in m and v0 in m/s.
    shear_modulus, viscosity : float
        G in Pa and eta0 in Pa s.
    alpha, conductivity : float
        1/K and W/(m K); the defaults mean no heating.
    heating : "carried" or "ambient"
    start : int
        The site whose state starts and ends each pass.

    Returns
    -------
    dict
        Totals of the periodic pass, shape (R, nd, nv): ``fn`` = sum f,
        ``fxs`` = sum f*s (signed), ``fxs_abs`` = sum |f*s| (the scale of
        fxs's rounding), ``nc`` contact sites, ``s2`` = sum s^2 over them,
        ``xisum`` and ``ximax`` = sum and max of xi over them, ``passes``
        (one number) the passes swept.  Per site, shape (R, nd, nv, n):
        ``w``, ``f``, ``contact`` (bool), ``xi`` (0 off contact) and
        ``push`` (the eq 13 force before the clip at 0, 0 off contact).
    """
    z = np.atleast_2d(np.asarray(profiles, dtype=float))
    d = np.atleast_1d(np.asarray(indentation, dtype=float))
    v = np.atleast_1d(np.asarray(velocity, dtype=float))
    if heating not in ("carried", "ambient"):
        raise ValueError(f"heating must be 'carried' or 'ambient', got {heating!r}")
    nr, n = z.shape
    lanes = (nr, d.size, v.size)
    k = 4.0 * shear_modulus * dx
    slope = (np.roll(z, -1, axis=1) - z) / dx

    # Site-major arrays (n, lanes): row i is site i of every lane.
    def per_lane(site_values):  # (R, n) -> (n, R*nd*nv)
        a = np.broadcast_to(site_values[:, None, None, :], lanes + (n,))
        return a.reshape(-1, n).T.copy()

    zs, ss = per_lane(z), per_lane(slope)
    dl = np.broadcast_to(d[None, :, None], lanes).ravel()
    vl = np.broadcast_to(v[None, None, :], lanes).ravel()

    if alpha > 0 and np.isfinite(conductivity):
        phi = 2.0 * alpha * viscosity * vl**2 * ss**2 / conductivity
        xi = lambertw(phi).real
    else:
        xi = np.zeros_like(ss)
    ratio = viscosity * np.exp(-xi) * vl / (shear_modulus * dx)  # tau_i/dt
    ratio0 = viscosity * vl / (shear_modulus * dx)               # tau0/dt
    with np.errstate(divide="ignore"):
        decay = np.where(ratio > 0, np.exp(-1.0 / ratio), 0.0)
        decay0 = np.where(ratio0 > 0, np.exp(-1.0 / ratio0), 0.0)
    taken = decay if heating == "carried" else np.broadcast_to(decay0, decay.shape)

    shape = (n, dl.size)
    w_site, f_site, push_site = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    contact_site = np.zeros(shape, dtype=bool)
    w = np.zeros(dl.size)          # undeformed ...
    e = decay0.copy()              # ... and never in contact
    for passes in range(1, max_passes + 1):
        w_in, e_in = w.copy(), e.copy()
        fn, fxs, fxs_abs, nc, s2, xisum, ximax = (np.zeros(dl.size) for _ in range(7))
        for step in range(n):
            i = (start - 1 - step) % n
            g = dl - zs[i]
            wf = w * e
            touch = g > wf
            push = np.where(touch, k * (g + ratio[i] * (g - w)), 0.0)
            f = np.maximum(push, 0.0)
            w = np.where(touch, g, wf)
            e = np.where(touch, taken[i], e)
            w_site[i], f_site[i], push_site[i], contact_site[i] = w, f, push, touch
            fn += f
            fxs += f * ss[i]
            fxs_abs += np.abs(f * ss[i])
            nc += touch
            s2 += np.where(touch, ss[i] ** 2, 0.0)
            xisum += np.where(touch, xi[i], 0.0)
            ximax = np.maximum(ximax, np.where(touch, xi[i], 0.0))
        if np.array_equal(w, w_in) and np.array_equal(e, e_in):
            break
    else:
        raise RuntimeError(f"chain_from_rest: no periodic state after {max_passes} passes")

    def totals(a):
        return a.reshape(lanes)

    def sites(a):
        return a.T.reshape(lanes + (n,))

    return dict(
        fn=totals(fn), fxs=totals(fxs), fxs_abs=totals(fxs_abs), nc=totals(nc).astype(int),
        s2=totals(s2), xisum=totals(xisum), ximax=totals(ximax), passes=passes,
        w=sites(w_site), f=sites(f_site), contact=sites(contact_site),
        xi=sites(np.where(contact_site, xi, 0.0)), push=sites(push_site),
    )


def assert_state_matches(state, ref, r, *, alpha=1.0, rtol=1e-12):
    """Every total of ``state`` (a pyfric SteadyState) equals lane r of ``ref``.

    ``ref`` is a :func:`chain_from_rest` result; r picks its profile.  F_N,
    F_x, gradz_cont (eq 23: sqrt(s2/N_cont) over the contact sites) and the
    mean and maximum dT = xi/alpha over the contact sites agree to ``rtol``
    (F_x relative to sum |f s|, the scale of its rounding: it is a signed
    sum); N_cont is equal.  Without contact, F_N = F_x = 0 and gradz_cont
    is NaN (docs/model.md section 3).
    """
    nc = ref["nc"][r]
    touching = nc > 0

    def close(name, actual, desired, scale=None):
        actual, desired = actual[touching], desired[touching]
        scale = np.abs(desired) if scale is None else scale[touching]
        err = np.abs(actual - desired)
        assert np.all(err <= rtol * scale), (
            f"{name}: max error {np.max(err / np.maximum(scale, 1e-300)):.3g} "
            f"(relative), rtol {rtol}\nkernel {actual}\nreference {desired}")

    np.testing.assert_array_equal(state.contact_count, nc)
    with np.errstate(invalid="ignore", divide="ignore"):
        close("normal_force", state.normal_force, ref["fn"][r])
        close("tangential_force", state.tangential_force, np.abs(ref["fxs"][r]),
              ref["fxs_abs"][r])
        close("contact_rms_slope", state.contact_rms_slope, np.sqrt(ref["s2"][r] / nc))
        close("mean_temperature_rise", state.mean_temperature_rise,
              ref["xisum"][r] / nc / alpha)
        close("max_temperature_rise", state.max_temperature_rise, ref["ximax"][r] / alpha)
    assert np.all(state.normal_force[~touching] == 0)
    assert np.all(state.tangential_force[~touching] == 0)
    assert np.all(np.isnan(state.contact_rms_slope[~touching]))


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
