"""The conical indenter: the analytic single-asperity case (section 3.1).

A rigid cone z0 = c|x| indented by d into the Kelvin chain and slid at v0.
Dimensionless velocity ``vc = c v0 eta / (G d)`` (eq 40); contact from
-a2 to a1 with ``a1 = d/c`` and ``a2 = d/c - v0 eta/G`` (eq 39).
"""

from __future__ import annotations

import numpy as np

from . import _validate as _v
from .contact import steady_state
from .material import Material
# eq 46 lives with the other cone relations of the thermal module.
from .thermal import mu_over_c_isothermal as mu_over_c

__all__ = ["mu_over_c", "normal_force", "tangential_force", "profile", "simulate"]


def normal_force(vc, shear_modulus, indentation, slope):
    """``|F_N|`` in N of eqs 41 (vc < 1) and 44 (vc > 1) for the 1-D model.

    ``2 G d^2/c (2 + vc^2)`` below vc = 1, ``2 G d^2/c (1 + 2 vc)`` above
    (the paper prints the two with opposite signs; magnitudes count).
    """
    vc = np.asarray(vc, dtype=float)
    pref = 2.0 * shear_modulus * indentation**2 / slope
    return pref * np.where(vc < 1.0, 2.0 + vc**2, 1.0 + 2.0 * vc)


def tangential_force(vc, shear_modulus, indentation, slope):
    """``|F_x|`` in N of eqs 42 and 44: ``2 G d^2 (4 vc - vc^2)`` or ``2 G d^2 (1 + 2 vc)``."""
    vc = np.asarray(vc, dtype=float)
    pref = 2.0 * shear_modulus * indentation**2
    return pref * np.where(vc < 1.0, 4.0 * vc - vc**2, 1.0 + 2.0 * vc)


def profile(slope, indentation, n_sites, *, margin=0.05):
    """A cone z0 = c|x| sampled on n sites, and its spacing dx.

    The domain is [-(1+margin) a1, (1+margin) a1] with a1 = d/c: the
    contact never extends beyond a1 in front of the tip nor a1 behind it
    (a2 <= a1), and material that has left the cone carries no force, so
    nothing outside the domain contributes.  Material enters undeformed at
    the right end (``periodic=False``).

    Returns
    -------
    z0 : ndarray (n_sites,)
        Heights in m.
    dx : float
        Spacing in m.
    """
    slope = _v.real("slope", slope, low=0.0, low_open=True)
    indentation = _v.real("indentation", indentation, low=0.0, low_open=True)
    n_sites = _v.integer("n_sites", n_sites, minimum=3)
    margin = _v.real("margin", margin, low=0.0, low_open=True)
    half = (1.0 + margin) * indentation / slope
    x = np.linspace(-half, half, n_sites)
    return slope * np.abs(x), float(x[1] - x[0])


def simulate(vc, material, *, slope=0.1, indentation=1e-6, n_sites=20_001, heating=None):
    """mu/c of the simulated cone for dimensionless velocities vc (Fig 9 dots).

    Parameters
    ----------
    vc : float or array_like
        c v0 eta0 / (G d), >= 0.
    material : Material
    slope : float
        Cone slope c (> 0).
    indentation : float
        d in m (> 0).
    n_sites : int
        Sites across the domain of :func:`profile`.  The default 20001
        reproduces eq 46 to 0.05 % at vc = 0.1 (0.5 % at vc = 0.01; the
        error falls as 1/n_sites and grows as 1/vc, since the contact
        behind the tip is v0 tau = vc a1 long).
    heating : None, "carried" or "ambient"
        As for :func:`pyfric.contact.steady_state`.

    Returns
    -------
    ndarray
        mu/c for each vc (NaN where there is no contact).
    """
    if not isinstance(material, Material):
        raise ValueError(f"material must be a pyfric.Material, got {type(material).__name__}")
    vc_arr = np.atleast_1d(np.asarray(vc, dtype=float))
    if np.any(~(vc_arr >= 0)) or np.any(~np.isfinite(vc_arr)):
        raise ValueError("vc must be finite and >= 0")
    if material.viscosity <= 0:
        raise ValueError("material.viscosity must be > 0 to define vc")
    z0, dx = profile(slope, indentation, n_sites)
    v0 = vc_arr * material.shear_modulus * indentation / (slope * material.viscosity)
    res = steady_state(z0, dx, indentation, v0, material, periodic=False, heating=heating)
    out = res.mu[0] / slope
    return float(out[0]) if np.ndim(vc) == 0 else out
