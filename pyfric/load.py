"""Load control: the steady state at a given normal force (docs/model.md section 6).

Experiments fix the normal load F_N, not the indentation d.  For every
requested load and velocity, :func:`steady_state_at_load` finds the d at
which the one-pass steady state of :func:`pyfric.contact.steady_state`
carries that load, by a safeguarded bracketing iteration (Illinois
regula falsi with bisection steps) that advances all cases together: one
kernel call per iteration over the (d, v0) pairs still iterating.

What it relies on (docs/model.md section 6).  F_N(d) = 0 at d = min(z0),
where contact begins.  Without heating F_N(d) is continuous and strictly
increasing above it, so each load has exactly one indentation and the
iteration finds it.  The elastic limit bounds it from below,
F_N(d, v0) >= k sum_i max(d - z0_i, 0) (k = 4 G dx).  With
t_i = k (w_i + (tau/dt)(w_i - w_{i+1})), a contact site has f_i >= t_i
(eq 13, clipped at 0), a free site t_i <= 0 (its w_i = w_{i+1} exp(-dt/tau)
gives t_i = k w_{i+1} (exp(-dt/tau) - (tau/dt)(1 - exp(-dt/tau)))), and the
damper terms of sum_i t_i cancel around the ring (leave k (tau/dt) w_1 >= 0
on a single asperity); so F_N >= sum_i t_i >= k sum_i w_i, and
w_i >= max(g_i, 0).  The inverse of that piecewise-linear curve, computed
exactly from the sorted profile, is therefore an upper end of the bracket;
the lower end, d = min(z0), costs no kernel call.  (With heating tau
differs between sites, the damper terms no longer cancel and the bound
fails -- by a factor of 1000 at high speed -- so the upper end is expanded
until it brackets.)

With heating the site viscosities depend on v0 and the slope only, but
docs/model.md section 6 states what holds instead of continuity.
Material reaches a site still relaxing at the rate of the viscosity it
carries (ambient, or that of its last contact); when the site starts to
touch, its force f = k (g + (tau_i/dt)(g - w_prev)) uses the site's own,
hotter tau_i, whose weaker damper does not balance that relaxation, so f
starts above 0 and F_N jumps upwards.

* "ambient": F_N(d) is strictly increasing, with upward jumps.  A load
  inside a jump has no steady state; the iteration then closes its
  bracket on the jump, down to adjacent doubles, and reports it
  (``load_attained`` False; the state returned is the one beside the jump
  nearest the request).  A load has at most one indentation.
* "carried" (the default): the touching site also hands its own viscosity
  to the material behind it, so F_N(d) can fall as well, and a load can
  be met (or jumped over) at several indentations -- on the paper's
  surfaces at vH >~ 10, for a sizeable share of the loads.  The bracket
  keeps F(lo) < F <= F(hi), so the iteration converges to an upward
  crossing of the request (a root or an upward jump), one of possibly
  several, the same one for the same case whatever the grid.  It then
  looks for others: it evaluates F_N at :data:`AMBIGUITY_PROBES`
  indentations below its final bracket [lo, hi] and as many above, at
  geometric distances of 1e-3 to 2 RMS heights of the profile.  A probe
  p < lo with F_N(p) >= F (F_N rises from 0 to F before p and falls below
  F again before lo) or a probe p > hi with F_N(p) < F (F_N falls below F
  after hi and must rise again) proves a crossing of the request other
  than the one returned: ``load_ambiguous`` is True.  That is a proof,
  but False only means that no probe found one.  Measured on 8
  realizations of the paper's surface (H = 0.7, seed 3) at vH = 13 to 300
  and 16 loads (fbar 1e-3 to 1.5): a scan of F_N(d) on a 2.5e-4 h grid
  finds 39 ambiguous loads; the probes flag 18, 14 of them among those 39
  (the other 4 lie between the scan's points).  A count of flags is a
  lower bound: there, 18 where at least 43 exist.  The probes cost one kernel call of
  2 x AMBIGUITY_PROBES evaluations per case, "carried" mode only.
"""

from __future__ import annotations

import warnings

import numpy as np

from . import _validate as _v
from .contact import (
    SteadyState,
    _check_heating,
    _check_material,
    _check_profile,
    _check_velocity,
    _grid_axis,
    _run_lanes,
    _velocity_rates,
)
from .prony import PronyMaterial

__all__ = ["steady_state_at_load", "AMBIGUITY_PROBES"]

#: Kernel evaluations per case before the iteration gives up.  Bisection
#: alone halves the bracket at least every third evaluation, and 64
#: halvings take any bracket of doubles down to adjacent numbers, so this
#: is reached only by a bug.
_MAX_EVALUATIONS = 300

#: Regula falsi steps allowed without the bracket halving before a
#: bisection step is forced (the safeguard that bounds the iteration).
_STEPS_PER_HALVING = 3

#: Probes on each side of the final bracket looking for another indentation
#: at which a "carried" heated chain meets the load (module notes).  At
#: geometric distances from 1e-3 to 2 RMS heights of the profile: where a
#: load of the paper's surfaces is crossed several times (vH 13 to 1000,
#: fbar 1e-3 to 2), the crossings span a median of 0.25 h in d, and less
#: than 1.7 h in 90 % of the cases.
AMBIGUITY_PROBES = 10
_PROBE_SPAN = (1e-3, 2.0)


def elastic_indentation(z0, spring_constant, normal_force):
    """d with k sum_i max(d - z0_i, 0) = F_N: the v0 = 0 load curve inverted.

    Exact for a piecewise-linear curve: sorted heights y_j = z_(j) - min z0
    and prefix sums Y_m; with m sites in contact F_N/k = m e - Y_m, so
    e = (F_N/k + Y_m)/m and d = min z0 + e.  Computed relative to min z0
    so that light contact (e much smaller than |d|) keeps its digits.

    Parameters
    ----------
    z0 : ndarray (n,)
        Profile in m.
    spring_constant : float
        k = 4 G dx in N/m.
    normal_force : ndarray
        F_N in N (> 0), any shape.

    Returns
    -------
    ndarray
        d in m, the shape of ``normal_force``.
    """
    y = np.sort(z0) - z0.min()
    prefix = np.cumsum(y)
    count = np.arange(1, y.size + 1)
    # F/k at d = z_(m): the m-1 lower sites are in contact; made monotone
    # against rounding so that searchsorted sees a sorted array.
    breaks = np.maximum.accumulate(count * y - prefix)
    u = np.asarray(normal_force, dtype=float) / spring_constant
    m = np.maximum(np.searchsorted(breaks, u, side="right"), 1)
    return z0.min() + (u + prefix[m - 1]) / m


def steady_state_at_load(
    profile,
    dx,
    normal_force,
    velocity,
    material,
    *,
    periodic=True,
    heating=None,
    rtol=1e-10,
) -> SteadyState:
    """Steady state at given normal forces F_N for every (F_N, v0).

    For each load and velocity, the indentation d whose steady state
    (:func:`pyfric.contact.steady_state`, eqs 10-23) carries the normal
    force F_N (docs/model.md section 6), and every other steady-state
    quantity there.

    Parameters
    ----------
    profile : array_like (n,)
        Rigid heights z0 in m, n >= 3 sites.
    dx : float
        Site spacing in m (> 0).
    normal_force : float or array_like (nf,)
        Requested F_N in N (> 0): the total normal force of the 1-D
        substitute model over its length L = n dx.  The dimensionless load
        is fbar = F_N / (4 G L h) (see
        :func:`pyfric.contact.steady_state_dimensionless`).
    velocity : float or array_like (nv,)
        v0 in m/s (>= 0, at most :func:`pyfric.contact.max_velocity`).
    material : Material or PronyMaterial
        A PronyMaterial is solved by :func:`pyfric.prony_load.steady_state_at_load`
        (docs/model.md section 8), which reports loads that no steady state
        carries in ``load_attained``.
    periodic : bool
        As :func:`pyfric.contact.steady_state`; a single asperity (False)
        needs a domain that covers the contact at the largest load.
    heating : None, "carried" or "ambient"
        As :func:`pyfric.contact.steady_state`.
    rtol : float
        Relative tolerance on F_N, in [1e-14, 0.1].  The default 1e-10 is
        far above the rounding of the force sum (about 1e-16 sqrt(n)) and
        puts d within about 1e-10 (d - min z0) of the exact root.

    Returns
    -------
    SteadyState
        ``control == "load"``; fields of shape (nf, nv);
        ``indentation`` (nf, nv) is the d found (m);
        ``requested_normal_force`` the loads asked for; ``normal_force``
        equals them within ``rtol`` where ``load_attained``;
        ``load_ambiguous`` True where another indentation was found that
        meets (or jumps over) the same load ("carried" heating only;
        always False without heating or with "ambient", where
        docs/model.md section 6 proves there is none); ``iterations``
        the kernel evaluations each case's iteration took.

    Warns
    -----
    RuntimeWarning
        When some load is not attained: F_N(d) jumps over it (a heated
        material, see the module notes), or it is below what double
        precision resolves in d (a load far below one site's worth of
        contact).  Those cases hold the steady state at the jump, the one
        with F_N nearest the request.  And when some load is shown to be
        met at more than one indentation ("carried", ``load_ambiguous``).

    Notes
    -----
    The iteration is Illinois' regula falsi on the bracket
    [min z0, elastic-limit root] (the latter expanded geometrically in the
    rare case it does not bound the root), with a bisection step whenever
    three steps have not halved the bracket.  Each iteration is one call
    of the chain kernel for the cases still iterating, so a case's result
    never depends on the others.  With heating, the per-site viscosities
    (consistency solves) of every velocity depend on v0 and the slopes,
    not on d: they are computed once, before the first iteration, and
    passed to every call (the same numbers as computing them in each).  Without heating the grid of the
    benchmark (16 loads from light to full contact x 32 speeds, N = 5000)
    takes about 4.5 evaluations per case on average, at most 8.

    With "carried" heating the result is one of possibly several
    indentations that carry the load (module notes); ``load_ambiguous``
    flags those where another was found, a lower bound on the ambiguous
    cases.
    """
    if isinstance(material, PronyMaterial):  # docs/model.md sections 6 and 8
        from . import prony_load
        return prony_load.steady_state_at_load(profile, dx, normal_force, velocity, material,
                                               periodic=periodic, heating=heating, rtol=rtol)
    z0, dx = _check_profile(profile, dx)
    material = _check_material(material)
    mode = _check_heating(heating, material)
    load = _v.real_array("normal_force", np.atleast_1d(normal_force), ndim=1, low=0.0,
                         low_open=True)
    v = _check_velocity("velocity", _grid_axis("velocity", velocity), material, dx)
    rtol = _v.real("rtol", rtol, low=1e-14, high=0.1)

    # Lanes in column order, as steady_state: lane a + nf*b is (load[a], v[b]).
    target = np.tile(load, v.size)
    lane_v = np.repeat(np.arange(1, v.size + 1, dtype=np.int32), load.size)  # 1-based
    k = 4.0 * material.shear_modulus * dx
    # With heating, each velocity's per-site rates are computed once here
    # rather than in every kernel call (the same bits either way).
    rates = _velocity_rates(z0, dx, periodic, v, material, mode)

    def evaluate(d, lanes):
        return _run_lanes(z0, dx, periodic, v, d, lane_v[lanes], material, mode, rates)

    d, fields, error, evaluations, bracket = _illinois(
        evaluate, target, z0.min(), elastic_indentation(z0, k, target), rtol)
    attained = error <= rtol * target
    if mode == "carried":
        ambiguous = _other_crossing(evaluate, target, bracket, z0)
    else:  # F_N(d) increasing: at most one crossing (docs/model.md section 6)
        ambiguous = np.zeros(target.size, dtype=bool)
    if not attained.all():
        worst = np.max(error[~attained] / target[~attained])
        warnings.warn(
            f"normal_force: {np.count_nonzero(~attained)} of {target.size} loads not "
            f"attained within rtol = {rtol:g} (worst relative miss {worst:.3g}): F_N(d) "
            f"jumps over them (heating = {mode!r}; docs/model.md section 6) or they are "
            "below the resolution of d; see SteadyState.load_attained",
            RuntimeWarning, stacklevel=2)
    if ambiguous.any():
        warnings.warn(
            f"normal_force: {np.count_nonzero(ambiguous)} of {target.size} loads are met "
            "at more than one indentation (heating = 'carried': F_N(d) is not monotonic, "
            "docs/model.md section 6); the one returned is one of them; see "
            "SteadyState.load_ambiguous", RuntimeWarning, stacklevel=2)
    grid = (load.size, v.size)

    def shaped(a):
        return a.reshape(grid, order="F").copy()

    return SteadyState(
        indentation=shaped(d), velocity=v, heating=mode, n_sites=z0.size, dx=dx,
        control="load", requested_normal_force=load, load_attained=shaped(attained),
        load_ambiguous=shaped(ambiguous), iterations=shaped(evaluations), **{name: shaped(a) for name, a in fields.items()},
    )


def _illinois(evaluate, target, d_min, d_upper, rtol):
    """Roots of F_N(d) = target for all lanes at once (safeguarded Illinois).

    evaluate(d, lanes) returns the kernel fields for the lanes ``lanes``
    (indices) at indentations d.  The bracket of a lane is [lo, hi] with
    F(lo) < target <= F(hi); it starts at lo = d_min (F = 0, known without
    a kernel call) and the first evaluation is at d_upper.  Returns the
    indentation, the fields and the |F - target| of the evaluation
    nearest the target for every lane, each lane's evaluation count, and
    the final bracket (lo, hi, bracketed): every evaluation below lo had
    F < target, every one above hi F >= target (hi is an evaluated point
    only where ``bracketed``).
    """
    nl = target.size
    lo = np.full(nl, d_min)
    hi = d_upper.astype(float)
    f_lo = -target  # F(d_min) - target: no contact at d_min
    f_hi = np.full(nl, np.nan)
    bracketed = np.zeros(nl, dtype=bool)  # F(hi) >= target known
    last_side = np.zeros(nl, dtype=np.int8)  # end replaced last: +1 hi, -1 lo
    width_ref = np.full(nl, np.inf)  # bracket width at the last halving
    since_halved = np.zeros(nl, dtype=np.int64)
    x = hi.copy()  # next indentation of each lane
    best_d = np.full(nl, np.nan)
    best_error = np.full(nl, np.inf)
    best = None
    evaluations = np.zeros(nl, dtype=np.int64)
    active = np.ones(nl, dtype=bool)

    while active.any():
        lanes = np.flatnonzero(active)
        if evaluations[lanes].max() >= _MAX_EVALUATIONS:
            raise RuntimeError("pyfric load control did not converge; this is a bug in "
                               "pyfric: please report it")
        xs = x[lanes]
        out = evaluate(xs, lanes)
        evaluations[lanes] += 1
        if best is None:
            best = {name: np.empty(nl, dtype=a.dtype) for name, a in out.items()}
        r = out["normal_force"] - target[lanes]
        better = np.abs(r) < best_error[lanes]
        kept = lanes[better]
        best_error[kept] = np.abs(r[better])
        best_d[kept] = xs[better]
        for name, a in out.items():
            best[name][kept] = a[better]

        # Update the brackets (Illinois: an end kept twice in a row has its
        # residual halved, which keeps regula falsi from stalling there).
        above = r >= 0
        up, down = lanes[above], lanes[~above]
        hi[up], f_hi[up] = xs[above], r[above]
        f_lo[up] = np.where(last_side[up] == 1, 0.5 * f_lo[up], f_lo[up])
        last_side[up] = 1
        bracketed[up] = True
        lo[down], f_lo[down] = xs[~above], r[~above]
        f_hi[down] = np.where(last_side[down] == -1, 0.5 * f_hi[down], f_hi[down])
        last_side[down] = -1

        done = np.abs(r) <= rtol * target[lanes]
        # A lane whose upper end is not known yet (F below the target at
        # the elastic estimate, possible with heating) expands it.
        # Scaling d - min z0 by target/F at least doubles it, and brackets
        # at once where F grows at least linearly in d - min z0.
        grow = lanes[~bracketed[lanes] & ~done]
        factor = np.clip(target[grow] / (target[grow] + f_lo[grow]), 2.0, 1e6)
        x[grow] = d_min + factor * (lo[grow] - d_min)
        hi[grow] = x[grow]

        step = lanes[bracketed[lanes] & ~done]
        width = hi[step] - lo[step]
        halved = width <= 0.5 * width_ref[step]
        width_ref[step] = np.where(halved, width, width_ref[step])
        since_halved[step] = np.where(halved, 0, since_halved[step] + 1)
        secant = (lo[step] * f_hi[step] - hi[step] * f_lo[step]) / (f_hi[step] - f_lo[step])
        middle = lo[step] + 0.5 * width
        use_secant = (since_halved[step] < _STEPS_PER_HALVING) & (secant > lo[step]) & (
            secant < hi[step])
        x[step] = np.where(use_secant, secant, middle)
        since_halved[step] = np.where(use_secant, since_halved[step], 0)
        # The bracket holds no double strictly inside: d is resolved to the
        # last bit and F still misses the target -- a jump of F_N(d).
        collapsed = step[~((x[step] > lo[step]) & (x[step] < hi[step]))]
        active[lanes[done]] = False
        active[collapsed] = False
    return best_d, best, best_error, evaluations, (lo, hi, bracketed)


def _other_crossing(evaluate, target, bracket, z0):
    """Lanes for which a probe proves another crossing of the target.

    Probes at lo - delta and hi + delta, delta geometric over
    _PROBE_SPAN RMS heights of z0: F(p) >= target at p < lo, or F(p) <
    target at p > hi (of a bracketed lane), means F_N(d) crosses the
    target outside [lo, hi] as well (module notes).  One kernel call.
    """
    lo, hi, bracketed = bracket
    scale = float(np.sqrt(np.mean((z0 - z0.mean()) ** 2)))
    delta = scale * np.geomspace(*_PROBE_SPAN, AMBIGUITY_PROBES)
    nl, m = target.size, delta.size
    below = lo[:, None] - delta[None, :]  # (lanes, probes)
    above = hi[:, None] + delta[None, :]
    lanes = np.repeat(np.arange(nl), 2 * m)
    d = np.concatenate([below, above], axis=1).ravel()
    force = evaluate(d, lanes)["normal_force"].reshape(nl, 2 * m)
    left = np.any(force[:, :m] >= target[:, None], axis=1)
    right = bracketed & np.any(force[:, m:] < target[:, None], axis=1)
    return left | right
