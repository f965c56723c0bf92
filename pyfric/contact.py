"""Steady sliding of the Kelvin chain over a rigid profile (eqs 10-23).

docs/model.md section 3 is the specification: the exact one-pass steady state
on a periodic profile (no iteration, no transient), and the single-asperity
mode in which undeformed material enters at the right end.  Indentations
are measured from the mean line and may be negative (light contact,
docs/model.md section 6); :func:`steady_state_at_load` (defined in
:mod:`pyfric.load`, re-exported here) finds the indentation for a given
normal force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _validate as _v
from ._kernels import chain_lanes as _chain_lanes
from ._kernels import chain_lanes_rated as _chain_lanes_rated
from ._kernels import chain_profile as _chain_profile
from ._kernels import chain_rates as _chain_rates
from .material import Material
from .prony import PronyMaterial

__all__ = [
    "MIN_STEP_OVER_RELAXATION",
    "SteadyState",
    "SteadyProfile",
    "max_velocity",
    "steady_state",
    "steady_state_at_load",
    "steady_state_dimensionless",
    "steady_profile",
]

#: Smallest dt/tau = dx G / (eta0 v0) accepted (docs/model.md section 6).
#: The chain carries a free compression as w*exp(-dt/tau) per step, so a
#: contact force depends on 1 - exp(-m dt/tau) after m free steps, which
#: double precision resolves only to about 1e-16/(dt/tau) relative: 1e-6
#: at this limit (measured against an expm1-based reference: 6e-7), and at
#: dt/tau < 1.1e-16 exp(-dt/tau) rounds to 1 and the one-pass start site
#: loses its contact.  Faster speeds are refused, never returned as NaN.
MIN_STEP_OVER_RELAXATION = 1e-10


@dataclass(frozen=True)
class SteadyState:
    """Steady-state totals on a grid of indentations (or loads) x velocities.

    Every 2-D field has shape ``(nd, nv)``: nd indentations
    (:func:`steady_state`, displacement control) or nd requested loads
    (:func:`steady_state_at_load`, load control) by nv velocities.

    Attributes
    ----------
    indentation : ndarray (nd,) or (nd, nv)
        d in m, measured from the mean line (negative in light contact).
        Displacement control: the 1-D axis that was asked for.  Load
        control (``control == "load"``): 2-D, the indentation found for
        each (load, velocity).
    velocity : ndarray (nv,)
        v0 in m/s.
    normal_force : ndarray
        F_N = sum_i f_i in N (eq 20, before it; 1-D substitute model).
    tangential_force : ndarray
        ``F_x = |sum_i f_i (z0[i+1] - z0[i]) / dx|`` in N (eq 20).
    mu : ndarray
        F_x / F_N (eq 21); NaN where there is no contact.
    contact_count : ndarray of int
        N_cont (eq 22); ``contact_length = contact_count * dx``.
    contact_rms_slope : ndarray
        gradz_cont of eq 23 (forward slopes over contact sites); NaN where
        there is no contact.
    mean_temperature_rise, max_temperature_rise : ndarray
        Mean and maximum over contact sites of dT = xi/alpha in K (eq 31,
        docs/model.md section 4); NaN where there is no contact; 0 for a
        material without heating.
    heating : str
        "none", "carried" or "ambient": the thermal model used.
    n_sites : int
        Number of sites N of the profile.
    dx : float
        Site spacing in m.
    control : str
        "displacement" (the indentation was given) or "load" (the normal
        force was given; docs/model.md section 6).
    requested_normal_force : ndarray (nd,) or None
        Load control: the requested F_N in N, the first axis.  None under
        displacement control.
    load_attained : ndarray of bool (nd, nv) or None
        Load control: True where ``normal_force`` equals the request within
        the solver's ``rtol``.  False only where F_N(d) jumps over the
        request (a heated material, see :func:`steady_state_at_load`); the
        fields then hold the state at the jump, with its own ``normal_force``.
        None under displacement control.
    load_ambiguous : ndarray of bool (nd, nv) or None
        Load control: True where the solver found a second indentation
        that meets (or jumps over) the same load, so that the state
        returned is one of several (heating "carried" only: F_N(d) need
        not be monotonic, docs/model.md section 6).  A proof where True; a
        lower bound on the ambiguous cases, not a guarantee of uniqueness,
        where False (see :mod:`pyfric.load`).  Always False without
        heating and with "ambient", where each load has at most one
        indentation.  None under displacement control.
    iterations : ndarray of int (nd, nv) or None
        Load control: kernel evaluations each case took (the iteration's
        kernel calls are ``iterations.max()``).  None under displacement
        control.
    """

    indentation: np.ndarray
    velocity: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    mu: np.ndarray
    contact_count: np.ndarray
    contact_rms_slope: np.ndarray
    mean_temperature_rise: np.ndarray
    max_temperature_rise: np.ndarray
    heating: str
    n_sites: int
    dx: float
    control: str = "displacement"
    requested_normal_force: np.ndarray | None = None
    load_attained: np.ndarray | None = None
    iterations: np.ndarray | None = None
    load_ambiguous: np.ndarray | None = None

    @property
    def contact_fraction(self) -> np.ndarray:
        """N_cont / N = L_cont / L (eq 22)."""
        return self.contact_count / self.n_sites

    @property
    def contact_length(self) -> np.ndarray:
        """L_cont = N_cont dx in m (eq 22)."""
        return self.contact_count * self.dx

    def to_dataset(self, *, rms_height=None, rms_slope=None, material=None):
        """This steady state as an :class:`xarray.Dataset`, labelled like a sweep.

        The variables and coordinates of :func:`pyfric.sweep` on SI axes,
        without its ``hurst`` and ``realization`` dimensions: ``mu``,
        ``F_N``, ``F_x``, ``contact_fraction``, ``gradz_cont`` (and
        ``mean_dT``, ``max_dT`` when heated) over the dimensions ``d`` (m)
        and ``v0`` (m/s).  A load-controlled state (``control == "load"``)
        has the dimension ``normal_force`` (the requested F_N in N) instead
        of ``d``, and the variables ``indentation`` (m), ``load_attained``
        and ``load_ambiguous``, as a sweep over ``normal_force``.

        Parameters
        ----------
        rms_height : float, optional
            h in m: adds the coordinate ``dbar = d/h`` along ``d``, or,
            with ``material``, ``fbar = F_N/(4 G L h)`` along
            ``normal_force`` (L = n dx).
        rms_slope : float, optional
            gradz: with ``rms_height`` and ``material``, adds
            ``v_h = eta0 v0 gradz/(G h)`` along ``v0``.
        material : Material, optional
            Recorded in the attributes (``material_*``, and chi with h).
        """
        from .sweeps._dataset import steady_state_dataset

        return steady_state_dataset(self, rms_height=rms_height, rms_slope=rms_slope,
                                    material=material)


@dataclass(frozen=True)
class SteadyProfile:
    """State of every site for one (d, v0): for plots such as Fig 3.

    Attributes
    ----------
    x : ndarray (n,)
        Site positions i*dx in m.
    rigid : ndarray (n,)
        Rigid profile shifted by the indentation, z0 - d, in m: the
        elastomer's undeformed surface is at 0 and it is compressed where
        the rigid surface dips below 0.
    elastomer : ndarray (n,)
        Deformed elastomer surface -w in m (w >= 0 the compression).
    force : ndarray (n,)
        f_i in N (eq 13), 0 off contact.
    contact : ndarray of bool (n,)
    temperature_rise : ndarray (n,)
        dT at contact sites in K (eq 31), 0 elsewhere and without heating.
    """

    x: np.ndarray
    rigid: np.ndarray
    elastomer: np.ndarray
    force: np.ndarray
    contact: np.ndarray
    temperature_rise: np.ndarray


def _check_profile(profile, dx):
    z0 = _v.real_array("profile", profile, ndim=1, min_size=3)
    dx = _v.real("dx", dx, low=0.0, low_open=True)
    return np.ascontiguousarray(z0), dx


def _check_material(material):
    if not isinstance(material, Material):
        raise ValueError(f"material must be a pyfric.Material, got {type(material).__name__}")
    return material


def _check_heating(heating, material):
    if heating is None:
        return "carried" if material.has_heating else "none"
    if heating not in ("carried", "ambient"):
        raise ValueError(f"heating must be None, 'carried' or 'ambient', got {heating!r}")
    return heating if material.has_heating else "none"


def _grid_axis(name, value):
    """A 1-D axis of finite values >= 0 (velocities, dimensionless speeds)."""
    return _v.real_array(name, np.atleast_1d(value), ndim=1, low=0.0)


def _indentation_axis(name, value):
    """A 1-D axis of finite indentations of any sign (docs/model.md section 6)."""
    return _v.real_array(name, np.atleast_1d(value), ndim=1)


def max_velocity(material, dx) -> float:
    """Largest v0 in m/s the chain resolves on spacing dx: dt/tau0 >= 1e-10.

    dt/tau0 = dx G / (eta0 v0) (docs/model.md sections 3 and 6); see
    :data:`MIN_STEP_OVER_RELAXATION`.  Heating only shortens tau, so the
    ambient tau0 = eta0/G sets the limit.  ``inf`` for eta0 = 0.

    Parameters
    ----------
    material : Material
    dx : float
        Site spacing in m (> 0).
    """
    material = _check_material(material)
    dx = _v.real("dx", dx, low=0.0, low_open=True)
    if material.viscosity == 0.0:
        return np.inf
    return dx * material.shear_modulus / (material.viscosity * MIN_STEP_OVER_RELAXATION)


def _check_velocity(name, v, material, dx):
    """Refuse speeds above :func:`max_velocity` (v: validated array >= 0;
    material and dx validated)."""
    if material.viscosity == 0.0:
        return v
    # max_velocity without re-validating its arguments: this runs on every call
    vmax = dx * material.shear_modulus / (material.viscosity * MIN_STEP_OVER_RELAXATION)
    if v.max() > vmax:
        raise ValueError(
            f"{name} must be <= {vmax:.6g} m/s for this material and dx = {dx:.6g} m "
            f"(dt/tau0 = dx G/(eta0 v0) >= {MIN_STEP_OVER_RELAXATION:g}: beyond, "
            f"exp(-dt/tau0) is too close to 1 for double precision), max is {v.max():.6g}"
        )
    return v


def _velocity_rates(z0, dx, periodic, velocity, material, mode):
    """Per-site rates of every velocity for :func:`_run_lanes` (None without heating).

    The kernel's chain_rates: a heated velocity's rates depend on the
    profile, the material and the speed only, so a caller that evaluates
    the same velocities at many indentations (load control) computes them
    once.  The arrays are opaque (kernel site order) and belong to exactly
    these arguments.  Arguments are validated by the caller.
    """
    if mode == "none":
        return None
    ratio, decay, xi, heated, status = _chain_rates(
        n=z0.size, z0=z0, dx=dx, periodic=int(bool(periodic)), nv=velocity.size,
        v=velocity, shear_modulus=material.shear_modulus, viscosity=material.viscosity,
        heat_coef=material.heat_coefficient, ambient=int(mode == "ambient"),
        nr=z0.size + z0.size % 2,
    )
    if status != 0:
        raise _v.status_error("chain_rates", status)
    return ratio, decay, xi, heated


def _friction_of_totals(fn, fxs, nc, s2):
    """(F_x, N_cont, in contact, mu, gradz_cont) from a kernel's per-case sums.

    F_x = |sum f s| (eq 20), mu = F_x/F_N and gradz_cont = sqrt(s2/N_cont)
    (eq 23), NaN where a case has no contact (docs/model.md section 3).
    Shared by the Kelvin and the Prony chains.
    """
    fx = np.abs(fxs)
    nc = np.asarray(nc, dtype=np.int64)
    touching = nc > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        mu = np.where(touching & (fn > 0), fx / fn, np.nan)
        slope = np.where(touching, np.sqrt(s2 / np.maximum(nc, 1)), np.nan)
    return fx, nc, touching, mu, slope


def _run_lanes(z0, dx, periodic, velocity, d, lane_v, material, mode, rates=None):
    """Kernel totals for lanes (d[l], velocity[lane_v[l] - 1]).

    ``lane_v`` holds 1-based velocity indices (int32, the kernel's own).
    ``rates``: None, or :func:`_velocity_rates` of the same z0, dx,
    periodic, velocity, material and mode (the same results, bit for bit,
    without computing the rates again).

    Returns the dict of per-lane fields of :class:`SteadyState` (1-D,
    length len(d)).  Arguments are validated by the caller.
    """
    args = dict(
        n=z0.size, z0=z0, dx=dx, periodic=int(bool(periodic)), nv=velocity.size,
        v=velocity, nl=d.size, d=d, lane_v=lane_v,
        shear_modulus=material.shear_modulus, viscosity=material.viscosity,
        heat_coef=material.heat_coefficient, ambient=int(mode == "ambient"),
    )
    if rates is None:
        fn, fxs, nc, s2, xisum, ximax, status = _chain_lanes(**args)
    else:
        ratio, decay, xi, heated = rates
        fn, fxs, nc, s2, xisum, ximax, status = _chain_lanes_rated(
            **args, nr=ratio.shape[0], ratio=ratio, decay=decay, xi=xi, heated=heated)
    if status != 0:
        raise _v.status_error("chain_lanes", status)
    fx, nc, touching, mu, slope = _friction_of_totals(fn, fxs, nc, s2)
    with np.errstate(invalid="ignore", divide="ignore"):
        if mode == "none":
            dt_mean = np.zeros_like(fn)
            dt_max = np.zeros_like(fn)
        else:
            dt_mean = np.where(touching, xisum / np.maximum(nc, 1) / material.alpha, np.nan)
            dt_max = np.where(touching, ximax / material.alpha, np.nan)
    return dict(normal_force=fn, tangential_force=fx, mu=mu, contact_count=nc,
                contact_rms_slope=slope, mean_temperature_rise=dt_mean,
                max_temperature_rise=dt_max)


def steady_state(
    profile,
    dx,
    indentation,
    velocity,
    material,
    *,
    periodic=True,
    heating=None,
) -> SteadyState:
    """Exact steady state of the chain on ``profile`` for every (d, v0).

    Parameters
    ----------
    profile : array_like (n,)
        Rigid heights z0 in m, n >= 3 sites; any profile works (synthesized
        or a measured line scan).  Site i is at x = i*dx.
    dx : float
        Site spacing in m (> 0).
    indentation : float or array_like (nd,)
        d in m, any finite value, measured from the mean line z0 = 0 (eq
        19; docs/model.md section 6).  Contact needs d > min(z0) (about -3h
        on a rough surface); below it the result is no contact (F_N = 0,
        N_cont = 0, mu NaN), not an error.
    velocity : float or array_like (nv,)
        v0 in m/s (>= 0); 0 is the elastic limit.  At most
        :func:`max_velocity` (dt/tau0 >= 1e-10).
    material : Material or PronyMaterial
        A PronyMaterial (docs/model.md section 8) is solved by
        :func:`pyfric.prony_contact.steady_state`.
    periodic : bool
        True: periodic profile, exact one-pass steady state.  False: a
        single asperity; undeformed material enters at the right end (the
        domain must extend past the contact).
    heating : None, "carried" or "ambient"
        Free relaxation of heated material (docs/model.md section 4): "carried"
        (the default for a heated material) keeps the viscosity of the last
        contact while the element relaxes freely; "ambient" relaxes at
        eta0.  At a contact site of forward slope s the viscosity is
        eta0 exp(-xi) with xi = W(2 alpha eta0 v0^2 s^2 / lambda) (eq 31).
        Ignored for a material without heating.

    Returns
    -------
    SteadyState
        Fields of shape (nd, nv); ``indentation`` is the 1-D axis.

    See Also
    --------
    steady_state_at_load : the same at given normal forces.
    """
    if isinstance(material, PronyMaterial):  # docs/model.md section 8
        from . import prony_contact
        return prony_contact.steady_state(profile, dx, indentation, velocity, material,
                                          periodic=periodic, heating=heating)
    z0, dx = _check_profile(profile, dx)
    material = _check_material(material)
    mode = _check_heating(heating, material)
    d = _indentation_axis("indentation", indentation)
    v = _check_velocity("velocity", _grid_axis("velocity", velocity), material, dx)
    # lanes in column order: lane a + nd*b is (d[a], v[b])
    fields = _run_lanes(z0, dx, periodic, v, np.tile(d, v.size),
                        np.repeat(np.arange(1, v.size + 1, dtype=np.int32), d.size),
                        material, mode)
    fields = {k: a.reshape((d.size, v.size), order="F") for k, a in fields.items()}
    return SteadyState(indentation=d, velocity=v, heating=mode, n_sites=z0.size, dx=dx,
                       **fields)


def steady_state_dimensionless(
    profile,
    dx,
    dbar=None,
    v_h=None,
    material=None,
    *,
    fbar=None,
    rms_height=None,
    rms_slope=None,
    periodic=True,
    heating=None,
    rtol=1e-10,
) -> SteadyState:
    """:func:`steady_state` on dimensionless axes dbar = d/h and vH.

    ``vH = eta0 v0 gradz / (G h)`` (after eq 64).  Give exactly one of
    ``dbar`` (displacement control) and ``fbar`` (load control,
    :func:`steady_state_at_load`).

    Parameters
    ----------
    profile, dx
        As :func:`steady_state`.
    dbar : float or array_like, optional
        d/h, any finite value (light contact: down to min(z0)/h, about -3).
    v_h : float or array_like
        vH (>= 0).
    material : Material
    fbar : float or array_like, optional
        Dimensionless load ``F_N / (4 G L h)`` with L = n dx (> 0;
        docs/model.md section 6).  In the elastic limit it is the mean of
        max(d - z0, 0)/h over the sites.
    rms_height, rms_slope : float, optional
        h and gradz; default to the profile's own RMS height and its
        discrete eq 14 slope.  Pass the ensemble values (e.g.
        :func:`pyfric.surface.rms_slope_exact`) to put several realizations
        on the same axes.
    periodic, heating
        As :func:`steady_state`.
    rtol : float
        Load control only: as :func:`steady_state_at_load`.

    Returns
    -------
    SteadyState
        d and v0 in SI; under load control ``requested_normal_force`` holds
        fbar * 4 G L h in N.
    """
    z0, dx = _check_profile(profile, dx)
    material = _check_material(material)
    if rms_height is None:
        rms_height = float(np.sqrt(np.mean((z0 - z0.mean()) ** 2)))
    if rms_slope is None:
        rms_slope = float(np.sqrt(np.mean(((np.roll(z0, -1) - z0) / dx) ** 2)))
    h = _v.real("rms_height", rms_height, low=0.0, low_open=True)
    gradz = _v.real("rms_slope", rms_slope, low=0.0, low_open=True)
    if (dbar is None) == (fbar is None):
        raise ValueError("give exactly one of dbar (d/h) and fbar (F_N/(4 G L h))")
    if v_h is None:
        raise ValueError("v_h is required: the dimensionless velocities (>= 0)")
    v_h = _grid_axis("v_h", v_h)
    if material.viscosity == 0.0:
        raise ValueError("material.viscosity must be > 0 for dimensionless velocities")
    v0 = material.velocity(v_h, h, gradz)
    if dbar is not None:
        dbar = _indentation_axis("dbar", dbar)
        return steady_state(z0, dx, dbar * h, v0, material, periodic=periodic,
                            heating=heating)
    fbar = _v.real_array("fbar", np.atleast_1d(fbar), ndim=1, low=0.0, low_open=True)
    load = fbar * (4.0 * material.shear_modulus * z0.size * dx * h)
    return steady_state_at_load(z0, dx, load, v0, material, periodic=periodic,
                                heating=heating, rtol=rtol)


def steady_profile(
    profile, dx, indentation, velocity, material, *, periodic=True, heating=None
) -> SteadyProfile:
    """The steady state of one (d, v0) site by site (Fig 3).

    Arguments as :func:`steady_state`, with scalar ``indentation`` (any
    finite d in m; below min(z0) no site is in contact) and ``velocity``.
    """
    if isinstance(material, PronyMaterial):  # docs/model.md section 8
        from . import prony_contact
        return prony_contact.steady_profile(profile, dx, indentation, velocity, material,
                                            periodic=periodic, heating=heating)
    z0, dx = _check_profile(profile, dx)
    material = _check_material(material)
    mode = _check_heating(heating, material)
    d = _v.real("indentation", indentation)
    v = _v.real("velocity", velocity, low=0.0)
    _check_velocity("velocity", np.array([v]), material, dx)
    w, f, contact, xi, status = _chain_profile(
        n=z0.size, z0=z0, dx=dx, periodic=int(bool(periodic)), d=d, v=v,
        shear_modulus=material.shear_modulus, viscosity=material.viscosity,
        heat_coef=material.heat_coefficient, ambient=int(mode == "ambient"),
    )
    if status != 0:
        raise _v.status_error("chain_profile", status)
    dt = xi / material.alpha if mode != "none" else np.zeros_like(xi)
    return SteadyProfile(
        x=np.arange(z0.size) * dx, rigid=z0 - d, elastomer=-w, force=f,
        contact=contact.astype(bool), temperature_rise=dt,
    )


# Load control lives in its own module, which builds on the helpers above;
# imported last because it imports them from here.
from .load import steady_state_at_load  # noqa: E402
