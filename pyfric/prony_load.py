"""Load control of the Prony (generalized Maxwell) chain: docs/model.md sections 6 and 8.

:func:`pyfric.contact.steady_state_at_load` calls :func:`steady_state_at_load`
here for a :class:`pyfric.PronyMaterial`.  It finds, for every requested
normal force and speed, the indentation whose periodic steady state
(:func:`pyfric.prony_contact.steady_state`) carries that force.

What is known about F_N(d) (measured, docs/model.md section 6): the proof
of section 6 for the Kelvin chain does not carry over, because a free
Prony element can recover (its compression w can rise while it is free, as
its arms relax), and because the pass map is discontinuous where a site
starts to touch.  Where the periodic steady state exists, F_N(d) was
continuous and increasing on every profile and speed tried; but there are
narrow intervals of d where one pass has no fixed point at all (the
kernel's Newton iteration alternates between two contact sets and the
transient settles into a cycle of several passes), and across such a gap
F_N can rise (a load inside the rise is carried by no steady state) or fall
(a load is carried on both sides of the gap).  The iteration therefore
treats an indentation without a steady state as a hole in the bracket, not
as an error, and reports what it cannot deliver: ``load_attained`` is False
where no steady state carries the load within ``rtol`` (the fields hold the
steady state nearest the request, at the gap's edge), and where a load is
carried at two indentations the one returned is the one this iteration
finds, the same for the same case whatever the grid.

Each iteration is one batched evaluation of the cases still iterating,
grouped by speed: one call of :func:`pyfric.prony_contact.steady_state` per
velocity, with all that velocity's indentations (a kernel entry point for
(d, velocity-index) pairs would make it one call).
"""

from __future__ import annotations

import warnings

import numpy as np

from . import _validate as _v
from . import prony_contact
from .contact import SteadyState, _check_profile, _grid_axis, _indentation_axis
from .load import _MAX_EVALUATIONS, _STEPS_PER_HALVING, elastic_indentation

__all__ = ["steady_state_at_load", "steady_state_or_nan"]

#: SteadyState fields of every evaluation (the temperature fields are 0).
_FIELDS = ("normal_force", "tangential_force", "mu", "contact_count", "contact_rms_slope",
           "mean_temperature_rise", "max_temperature_rise")


def steady_state_at_load(profile, dx, normal_force, velocity, material, *, periodic=True,
                         heating=None, rtol=1e-10) -> SteadyState:
    """Steady state of the Prony chain at given normal forces, for every (F_N, v0).

    Arguments and result as :func:`pyfric.contact.steady_state_at_load`
    with a :class:`pyfric.PronyMaterial` (docs/model.md section 8; flash
    heating is not modelled, ``heating`` must be None).  The bracket's
    upper end is the elastic-limit root of the equilibrium spring
    k = 4 G_inf dx (for a liquid, G_inf = 0 on a single asperity, of the
    instantaneous modulus), expanded where it does not bracket.

    Returns
    -------
    SteadyState
        ``control == "load"``, fields (nf, nv).  ``load_attained`` is False
        where no periodic steady state carries the load within ``rtol``:
        the load lies in a gap of F_N(d) (an interval of d without a
        periodic steady state, across which F_N rises; see the module
        notes), or it is below the resolution of d.  Those entries hold
        the steady state nearest the request.

    Warns
    -----
    RuntimeWarning
        When some load is not attained.
    """
    z0, dx = _check_profile(profile, dx)
    prony_contact._check(material, heating, periodic)  # ValueError before any kernel runs
    load = _v.real_array("normal_force", np.atleast_1d(normal_force), ndim=1, low=0.0,
                         low_open=True)
    v = _grid_axis("velocity", velocity)
    rtol = _v.real("rtol", rtol, low=1e-14, high=0.1)
    if material.equilibrium_modulus == 0.0 and np.any(v == 0.0):
        raise ValueError("velocity must be > 0 for a material with equilibrium_modulus = 0: "
                         "at v0 = 0 every arm has relaxed and a liquid carries no load")

    # Lanes in column order, as steady_state: lane a + nf*b is (load[a], v[b]).
    target = np.tile(load, v.size)
    lane_v = np.repeat(np.arange(v.size), load.size)
    stiffness = material.equilibrium_modulus or material.instantaneous_modulus
    k = 4.0 * stiffness * dx

    def evaluate(d, lanes):
        return _evaluate(z0, dx, periodic, material, d, v, lane_v[lanes])

    d, fields, error, evaluations = _solve(
        evaluate, target, z0.min(), elastic_indentation(z0, k, target), rtol)
    attained = error <= rtol * target
    if not attained.all():
        worst = np.max(error[~attained] / target[~attained])
        warnings.warn(
            f"normal_force: {np.count_nonzero(~attained)} of {target.size} loads not "
            f"attained within rtol = {rtol:g} (worst relative miss {worst:.3g}): no periodic "
            "steady state of the Prony chain carries them (a gap of F_N(d), docs/model.md "
            "section 6) or they are below the resolution of d; see SteadyState.load_attained",
            RuntimeWarning, stacklevel=3)
    grid = (load.size, v.size)

    def shaped(a):
        return a.reshape(grid, order="F").copy()

    return SteadyState(
        indentation=shaped(d), velocity=v, heating="none", n_sites=z0.size, dx=dx,
        control="load", requested_normal_force=load, load_attained=shaped(attained),
        # No second indentation is searched for (the probes of the heated
        # Kelvin chain's "carried" mode do not apply): none found.
        load_ambiguous=np.zeros(grid, dtype=bool), iterations=shaped(evaluations), **{name: shaped(a) for name, a in fields.items()},
    )


def steady_state_or_nan(profile, dx, indentation, velocity, material, *,
                        periodic=True) -> SteadyState:
    """:func:`pyfric.prony_contact.steady_state`, with NaN where one pass has no fixed point.

    :func:`pyfric.contact.steady_state` refuses a whole grid when one of
    its (d, v0) has no periodic steady state (an interval of d a few 1e-4 h
    wide, docs/model.md section 6).  A sweep must not lose its other cases
    to it: here every field of such a case is NaN, ``contact_count``
    included (so it is a float array; elsewhere it counts sites, and NaN
    tells "no steady state" apart from "no contact", which has count 0).
    The other cases are those of ``steady_state``, to the bit.
    """
    z0, dx = _check_profile(profile, dx)
    d = _indentation_axis("indentation", indentation)
    v = _grid_axis("velocity", velocity)
    try:
        return prony_contact.steady_state(z0, dx, d, v, material, periodic=periodic)
    except RuntimeError as exc:
        if not _no_steady_state(exc):
            raise
    # lanes in column order: lane a + nd*b is (d[a], v[b])
    out = _evaluate(z0, dx, periodic, material, np.tile(d, v.size), v,
                    np.repeat(np.arange(v.size), d.size))
    missing = np.isnan(out["normal_force"])
    out["contact_count"] = np.where(missing, np.nan, out["contact_count"])
    fields = {name: a.reshape((d.size, v.size), order="F") for name, a in out.items()}
    return SteadyState(indentation=d, velocity=v, heating="none", n_sites=z0.size, dx=dx,
                       **fields)


def _no_steady_state(exc) -> bool:
    """Whether a RuntimeError of prony_contact is "no periodic steady state"
    (and not a kernel status, which is a bug and propagates)."""
    return "did not converge" in str(exc)


def _evaluate(z0, dx, periodic, material, d, v, lane_v):
    """The fields of lanes (d[l], v[lane_v[l]]); NaN force where no periodic steady state.

    One call of prony_contact.steady_state per velocity, with all its
    lanes.  That function refuses a whole call if one of its cases has no
    periodic steady state; the call is then split in halves until the
    cases without one are isolated (a few more calls, only then).
    """
    out = {name: np.full(d.size, np.nan) for name in _FIELDS}
    out["contact_count"] = np.zeros(d.size, dtype=np.int64)

    def fill(sel, speed):
        try:
            res = prony_contact.steady_state(z0, dx, d[sel], speed, material,
                                             periodic=periodic)
        except RuntimeError as exc:
            if not _no_steady_state(exc):
                raise
            if sel.size > 1:
                fill(sel[: sel.size // 2], speed)
                fill(sel[sel.size // 2:], speed)
            return  # a single case without a steady state keeps NaN
        for name in _FIELDS:
            out[name][sel] = getattr(res, name)[:, 0]

    for j in np.unique(lane_v):
        fill(np.flatnonzero(lane_v == j), v[j])
    return out


def _solve(evaluate, target, d_min, d_upper, rtol):
    """Roots of F_N(d) = target for all lanes at once, where F_N may have holes.

    The iteration of :func:`pyfric.load._illinois` (Illinois' regula falsi
    on [lo, hi] with F(lo) < target <= F(hi), bisection when three steps
    have not halved the bracket, the upper end expanded until it brackets),
    with one addition: an evaluation may have no result (NaN force: no
    periodic steady state there).  Such a point is recorded in the lane's
    *hole* [h_lo, h_hi] (the hull of the failed points inside the bracket,
    assumed to hold no steady state), and while the bracket contains a
    hole the lane bisects the two pieces beside it, [lo, h_lo] and
    [h_hi, hi], in turn.  A result there either moves the bracket past the
    hole (back to regula falsi) or shrinks the piece.  When both pieces are
    below ``rtol (hi - d_min)`` the hole's middle is tried once (two holes
    may have merged); if it has no steady state either, the load lies in
    the hole and the lane stops, its best evaluation the nearest edge.
    """
    nl = target.size
    lo = np.full(nl, d_min)
    hi = d_upper.astype(float)
    f_lo = -target  # F(d_min) - target: no contact at d_min
    f_hi = np.full(nl, np.nan)
    bracketed = np.zeros(nl, dtype=bool)
    last_side = np.zeros(nl, dtype=np.int8)
    width_ref = np.full(nl, np.inf)
    since_halved = np.zeros(nl, dtype=np.int64)
    hole_lo = np.full(nl, np.nan)  # NaN: no hole in the bracket
    hole_hi = np.full(nl, np.nan)
    probe_right = np.zeros(nl, dtype=bool)  # the piece bisected next: right of the hole
    middle_tried = np.zeros(nl, dtype=bool)
    x = hi.copy()
    best_d = np.full(nl, np.nan)
    best_error = np.full(nl, np.inf)
    best = None
    evaluations = np.zeros(nl, dtype=np.int64)
    active = np.ones(nl, dtype=bool)

    while active.any():
        lanes = np.flatnonzero(active)
        if evaluations[lanes].max() >= _MAX_EVALUATIONS:
            raise RuntimeError("pyfric load control of the Prony chain did not converge; "
                               "this is a bug in pyfric: please report it")
        xs = x[lanes]
        out = evaluate(xs, lanes)
        evaluations[lanes] += 1
        if best is None:
            best = {name: np.empty(nl, dtype=a.dtype) for name, a in out.items()}
        r = out["normal_force"] - target[lanes]
        ok = np.isfinite(r)

        # -- no steady state at xs: widen the bracket's hole; without an
        # upper end yet (the first evaluation, or an expansion, fell in a
        # hole), step back half way towards lo instead
        bad = lanes[~ok & bracketed[lanes]]
        x_bad = xs[~ok & bracketed[lanes]]
        fresh = np.isnan(hole_lo[bad])
        hole_lo[bad] = np.where(fresh, x_bad, np.fmin(hole_lo[bad], x_bad))
        hole_hi[bad] = np.where(fresh, x_bad, np.fmax(hole_hi[bad], x_bad))
        lost = lanes[~ok & ~bracketed[lanes]]
        x_lost = 0.5 * (lo[lost] + xs[~ok & ~bracketed[lanes]])

        # -- a result: the bracket and the best evaluation, as Illinois
        good, rg, xg = lanes[ok], r[ok], xs[ok]
        better = np.abs(rg) < best_error[good]
        kept = good[better]
        best_error[kept] = np.abs(rg[better])
        best_d[kept] = xg[better]
        for name, a in out.items():
            best[name][kept] = a[ok][better]
        above = rg >= 0
        up, down = good[above], good[~above]
        hi[up], f_hi[up] = xg[above], rg[above]
        f_lo[up] = np.where(last_side[up] == 1, 0.5 * f_lo[up], f_lo[up])
        last_side[up] = 1
        bracketed[up] = True
        lo[down], f_lo[down] = xg[~above], rg[~above]
        f_hi[down] = np.where(last_side[down] == -1, 0.5 * f_hi[down], f_hi[down])
        last_side[down] = -1
        # A result inside the hole splits it: keep the failed points on the
        # side that is still inside the bracket.
        inside = good[(xg > hole_lo[good]) & (xg < hole_hi[good])]
        hole_lo[inside] = np.where(lo[inside] == x[inside], hole_hi[inside], hole_lo[inside])
        hole_hi[inside] = np.where(hi[inside] == x[inside], hole_lo[inside], hole_hi[inside])
        middle_tried[inside] = False
        # a hole no longer strictly inside the bracket is forgotten
        gone = lanes[~((hole_lo[lanes] > lo[lanes]) & (hole_hi[lanes] < hi[lanes]))]
        hole_lo[gone] = np.nan
        hole_hi[gone] = np.nan
        middle_tried[gone] = False

        done = np.zeros(nl, dtype=bool)
        done[good] = np.abs(rg) <= rtol * target[good]

        # -- the upper end not known yet: expand it (as Illinois)
        grow = good[~bracketed[good] & ~done[good]]
        factor = np.clip(target[grow] / (target[grow] + f_lo[grow]), 2.0, 1e6)
        x[grow] = d_min + factor * (lo[grow] - d_min)
        hi[grow] = x[grow]
        x[lost] = x_lost
        hi[lost] = x_lost

        # -- regula falsi where the bracket has no hole
        plain = lanes[bracketed[lanes] & ~done[lanes] & np.isnan(hole_lo[lanes])]
        width = hi[plain] - lo[plain]
        halved = width <= 0.5 * width_ref[plain]
        width_ref[plain] = np.where(halved, width, width_ref[plain])
        since_halved[plain] = np.where(halved, 0, since_halved[plain] + 1)
        secant = (lo[plain] * f_hi[plain] - hi[plain] * f_lo[plain]) / (f_hi[plain] - f_lo[plain])
        use_secant = (since_halved[plain] < _STEPS_PER_HALVING) & (secant > lo[plain]) & (
            secant < hi[plain])
        x[plain] = np.where(use_secant, secant, lo[plain] + 0.5 * width)
        since_halved[plain] = np.where(use_secant, since_halved[plain], 0)
        collapsed = plain[~((x[plain] > lo[plain]) & (x[plain] < hi[plain]))]

        # -- a hole in the bracket: bisect the pieces beside it in turn
        holed = lanes[bracketed[lanes] & ~done[lanes] & ~np.isnan(hole_lo[lanes])]
        resolution = rtol * (hi[holed] - d_min)
        left_open = hole_lo[holed] - lo[holed] > resolution
        right_open = hi[holed] - hole_hi[holed] > resolution
        go_right = right_open & (probe_right[holed] | ~left_open)
        go_left = left_open & ~go_right
        x[holed] = np.where(go_right, 0.5 * (hole_hi[holed] + hi[holed]),
                            0.5 * (lo[holed] + hole_lo[holed]))
        probe_right[holed] = go_left  # alternate
        shut = ~go_right & ~go_left
        try_middle = shut & ~middle_tried[holed] & (hole_hi[holed] > hole_lo[holed])
        x[holed[try_middle]] = 0.5 * (hole_lo[holed[try_middle]] + hole_hi[holed[try_middle]])
        middle_tried[holed[try_middle]] = True
        stuck = holed[(shut & ~try_middle) | ~((x[holed] > lo[holed]) & (x[holed] < hi[holed]))]

        active[lanes[done[lanes]]] = False
        active[collapsed] = False
        active[stuck] = False
    return best_d, best, best_error, evaluations
