"""Steady sliding of the Kelvin chain over a rigid profile (eqs 10-23).

docs/model.md section 3 is the specification: the exact one-pass steady state
on a periodic profile (no iteration, no transient), and the single-asperity
mode in which undeformed material enters at the right end.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _validate as _v
from ._kernels import chain_grid as _chain_grid
from ._kernels import chain_profile as _chain_profile
from .material import Material

__all__ = [
    "SteadyState",
    "SteadyProfile",
    "steady_state",
    "steady_state_dimensionless",
    "steady_profile",
]


@dataclass(frozen=True)
class SteadyState:
    """Steady-state totals on a grid of indentations x velocities.

    Every 2-D field has shape ``(len(indentation), len(velocity))``.

    Attributes
    ----------
    indentation : ndarray (nd,)
        d in m.
    velocity : ndarray (nv,)
        v0 in m/s.
    normal_force : ndarray
        F_N = sum_i f_i in N (eq 20, before it; 1-D substitute model).
    tangential_force : ndarray
        F_x = |sum_i f_i (z0[i+1] - z0[i]) / dx| in N (eq 20).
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
        and ``v0`` (m/s).

        Parameters
        ----------
        rms_height : float, optional
            h in m: adds the coordinate ``dbar = d/h`` along ``d``.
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
    arr = _v.real_array(name, np.atleast_1d(value), ndim=1, low=0.0)
    return arr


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
        d in m (>= 0), measured from the mean line z0 = 0 (eq 19).
    velocity : float or array_like (nv,)
        v0 in m/s (>= 0); 0 is the elastic limit.
    material : Material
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
        Fields of shape (nd, nv).
    """
    z0, dx = _check_profile(profile, dx)
    material = _check_material(material)
    mode = _check_heating(heating, material)
    d = _grid_axis("indentation", indentation)
    v = _grid_axis("velocity", velocity)
    fn, fxs, nc, s2, xisum, ximax, status = _chain_grid(
        n=z0.size, z0=z0, dx=dx, periodic=int(bool(periodic)), nd=d.size, d=d,
        nv=v.size, v=v, shear_modulus=material.shear_modulus,
        viscosity=material.viscosity, heat_coef=material.heat_coefficient,
        ambient=int(mode == "ambient"),
    )
    if status != 0:
        raise _v.status_error("chain_grid", status)
    fx = np.abs(fxs)
    nc = np.asarray(nc, dtype=np.int64)
    touching = nc > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        mu = np.where(touching & (fn > 0), fx / fn, np.nan)
        slope = np.where(touching, np.sqrt(s2 / np.maximum(nc, 1)), np.nan)
        if mode == "none":
            dt_mean = np.zeros_like(fn)
            dt_max = np.zeros_like(fn)
        else:
            dt_mean = np.where(touching, xisum / np.maximum(nc, 1) / material.alpha, np.nan)
            dt_max = np.where(touching, ximax / material.alpha, np.nan)
    return SteadyState(
        indentation=d, velocity=v, normal_force=np.ascontiguousarray(fn),
        tangential_force=np.ascontiguousarray(fx), mu=mu, contact_count=nc,
        contact_rms_slope=slope, mean_temperature_rise=dt_mean,
        max_temperature_rise=dt_max, heating=mode, n_sites=z0.size, dx=dx,
    )


def steady_state_dimensionless(
    profile,
    dx,
    dbar,
    v_h,
    material,
    *,
    rms_height=None,
    rms_slope=None,
    periodic=True,
    heating=None,
) -> SteadyState:
    """:func:`steady_state` on dimensionless axes dbar = d/h and vH.

    ``vH = eta0 v0 gradz / (G h)`` (after eq 64).  ``rms_height`` h and
    ``rms_slope`` gradz default to the profile's own RMS height and its
    discrete eq 14 slope; pass the ensemble values (e.g.
    :func:`pyfric.surface.rms_slope_exact`) to put several realizations on
    the same axes.  The returned SteadyState carries d and v0 in SI.
    """
    z0, dx = _check_profile(profile, dx)
    material = _check_material(material)
    if rms_height is None:
        rms_height = float(np.sqrt(np.mean((z0 - z0.mean()) ** 2)))
    if rms_slope is None:
        rms_slope = float(np.sqrt(np.mean(((np.roll(z0, -1) - z0) / dx) ** 2)))
    h = _v.real("rms_height", rms_height, low=0.0, low_open=True)
    gradz = _v.real("rms_slope", rms_slope, low=0.0, low_open=True)
    dbar = _grid_axis("dbar", dbar)
    v_h = _grid_axis("v_h", v_h)
    if material.viscosity == 0.0:
        raise ValueError("material.viscosity must be > 0 for dimensionless velocities")
    return steady_state(
        z0, dx, dbar * h, material.velocity(v_h, h, gradz), material,
        periodic=periodic, heating=heating,
    )


def steady_profile(
    profile, dx, indentation, velocity, material, *, periodic=True, heating=None
) -> SteadyProfile:
    """The steady state of one (d, v0) site by site (Fig 3).

    Arguments as :func:`steady_state`, with scalar ``indentation`` and
    ``velocity``.
    """
    z0, dx = _check_profile(profile, dx)
    material = _check_material(material)
    mode = _check_heating(heating, material)
    d = _v.real("indentation", indentation, low=0.0)
    v = _v.real("velocity", velocity, low=0.0)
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
