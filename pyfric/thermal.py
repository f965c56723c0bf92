"""Thermally activated viscosity: the consistency equation and the heated cone.

Paper sections 2.5, 3.1 (eqs 47-54) and 3.6 (eqs 65-69); docs/model.md section 4.

The viscosity is ``eta = eta0*exp(-alpha*dT)`` (eq 26).  At a contact site
the temperature rise dT follows from the power dissipated in the damper
(eq 30), which itself depends on eta; in the dimensionless temperature
``xi = alpha*dT`` this is the consistency equation (eqs 31, 50, 68)

    xi = phi * exp(-xi),    phi = 2*alpha*eta0*v0**2*s**2/lambda >= 0,

with s the slope of the rigid surface at the site (s = c on a cone, where
``phi = chi*vc**2``, eq 49).  Its root is the principal branch of the
Lambert W function, ``xi = W0(phi)``; :func:`solve_consistency` computes it
in Fortran (a Taylor series, or one high-order correction of the log form;
vectorised, about one ulp).

The module also gives the approximations drawn in Fig 5, the heated-cone
relations of section 3.1 (eqs 46, 51, 52, 54, chi_c = 1/e and the
extremal velocity), and the material-level groups alpha, l_t (eq 65),
chi (eqs 49, 66) and beta.

All functions take scalars or arrays (broadcast together) and return a
float for scalar input, an ndarray otherwise.  SI units throughout.
"""

from __future__ import annotations

import math

import numpy as np

from . import _validate as _v
from ._kernels import thermal_solve as _thermal_solve

# Boltzmann's constant in J/K, exact in the SI since 2019 (scipy.constants.k;
# written out because importing scipy.constants costs 0.15 s per `import pyfric`).
_BOLTZMANN = 1.380649e-23

__all__ = [
    "solve_consistency",
    "xi_series_small",
    "xi_asymptotic_log",
    "xi_asymptotic_loglog",
    "xi_star",
    "vt",
    "mu_over_c_isothermal",
    "mu_over_c_heated",
    "mu_over_c_temperature",
    "CHI_CRITICAL",
    "extremal_velocity",
    "alpha_from_halving",
    "alpha_from_activation",
    "thermal_length",
    "chi_rough",
    "beta",
]

#: Critical chi (section 3.1): for chi_cone < 1/e the heated cone reaches
#: mu/c = 1 at some speed, for chi_cone > 1/e it never does.
CHI_CRITICAL = math.exp(-1.0)


# --------------------------------------------------------------------------
# Argument handling
# --------------------------------------------------------------------------

def _real_values(name, value, *, low=None, low_open=False, allow_inf=False,
                 allow_nan=False):
    """``value`` as a float64 ndarray (any shape), checked; ValueError naming it.

    NaN fails every bound check silently when allow_nan is True (it is
    passed through), and is rejected otherwise.
    """
    try:
        arr = np.asarray(value)
    except Exception:  # ragged sequences and the like
        raise ValueError(f"{name} must be a real number or an array of real numbers")
    if arr.dtype.kind not in "biuf":
        raise ValueError(
            f"{name} must be a real number or an array of real numbers, "
            f"got dtype {arr.dtype}"
        )
    arr = arr.astype(np.float64)
    allowed = ("> " if low_open else ">= ") + f"{low}" if low is not None else "real"
    if not allow_nan and np.any(np.isnan(arr)):
        raise ValueError(f"{name} must be {allowed}, found NaN")
    if not allow_inf and np.any(np.isinf(arr)):
        raise ValueError(f"{name} must be finite and {allowed}, found inf")
    if low is not None:
        bad = arr <= low if low_open else arr < low
        if np.any(bad):
            raise ValueError(
                f"{name} must be {allowed} everywhere, got {arr[bad].flat[0]}"
            )
    return arr


def _out(result, *inputs):
    """A float if every input was a scalar, else the ndarray."""
    if all(np.ndim(x) == 0 for x in inputs):
        return float(result)
    return result


# --------------------------------------------------------------------------
# The consistency equation (eqs 31, 50, 68) and Fig 5
# --------------------------------------------------------------------------

def solve_consistency(phi):
    """Dimensionless temperature rise xi, the root of xi = phi*exp(-xi) (eq 50).

    The principal Lambert W function, ``xi = W0(phi)``, computed by the
    Fortran kernel: for phi <= 1/32 its Taylor series, otherwise a
    polynomial guess and one correction of high order on
    ``xi + ln(xi) = ln(phi)`` (no overflow for any phi); within about one
    ulp of a long-double reference and within 1e-15 relative of
    ``scipy.special.lambertw(phi).real`` over 1e-300 .. 1e300, many times
    faster.

    Parameters
    ----------
    phi : float or array_like, any shape
        ``phi = 2*alpha*eta0*v0**2*s**2/lambda`` (dimensionless, eqs 49,
        66), >= 0.  +inf and NaN are allowed (they give +inf and NaN).

    Returns
    -------
    xi : float or ndarray of the shape of phi
        ``xi = alpha*dT`` (dimensionless), >= 0; ``xi = 0`` exactly at
        ``phi = 0``.  The temperature rise is ``dT = xi/alpha`` (K) and the
        viscosity ``eta = eta0*exp(-xi)``.

    Raises
    ------
    ValueError
        If phi is not real or has a value < 0.
    """
    arr = _real_values("phi", phi, low=0.0, allow_inf=True, allow_nan=True)
    flat = np.ascontiguousarray(arr).ravel()
    if flat.size == 0:
        return arr.copy()
    # Keywords always: f2py reorders arguments whose size it can infer.
    xi, status = _thermal_solve(n=flat.size, phi=flat)
    if status != 0:
        raise _v.status_error("thermal_solve", status)
    return _out(xi.reshape(arr.shape), phi)


def xi_series_small(phi, order=2):
    """Small-phi series of the root of xi = phi*exp(-xi) (Fig 5, red).

    The Taylor series of W0 at 0, ``sum_k (-k)**(k-1)/k! * phi**k``
    truncated after ``phi**order``: order 1 gives ``xi = phi`` (the
    constant-viscosity temperature, eq 47), order 2 (default)
    ``xi = phi - phi**2``, order 3 adds ``+ 3/2 phi**3``.  Relative error
    O(phi**order); the series converges for phi < 1/e.

    Parameters
    ----------
    phi : float or array_like
        Dimensionless, finite, >= 0.
    order : int
        Highest power kept, >= 1.

    Returns
    -------
    float or ndarray
        The truncated series (dimensionless).
    """
    x = _real_values("phi", phi, low=0.0)
    order = _v.integer("order", order, minimum=1)
    total = np.zeros_like(x)
    for k in range(order, 0, -1):  # Horner in phi
        total = (total + (-k) ** (k - 1) / math.factorial(k)) * x
    return _out(total, phi)


def xi_asymptotic_log(phi):
    """Leading large-phi asymptote of the root: ``xi ~ ln(phi)`` (Fig 5).

    From ``xi + ln(xi) = ln(phi)`` dropping ``ln(xi)``; an upper bound of
    the root for phi > e, with relative error ``ln(ln(phi))/ln(phi)``.

    Parameters
    ----------
    phi : float or array_like
        Dimensionless, finite, > 0.

    Returns
    -------
    float or ndarray
        ``ln(phi)`` (dimensionless).
    """
    x = _real_values("phi", phi, low=0.0, low_open=True)
    return _out(np.log(x), phi)


def xi_asymptotic_loglog(phi):
    """Two-term large-phi asymptote: ``xi ~ ln(phi) - ln(ln(phi))`` (Fig 5).

    One fixed-point step of ``xi = ln(phi) - ln(xi)`` from ``xi = ln(phi)``;
    relative error ``~ ln(ln(phi))/ln(phi)**2``.

    Parameters
    ----------
    phi : float or array_like
        Dimensionless, finite, > 1 (so that ln(ln(phi)) exists).

    Returns
    -------
    float or ndarray
        ``ln(phi) - ln(ln(phi))`` (dimensionless).
    """
    x = _real_values("phi", phi, low=1.0, low_open=True)
    lx = np.log(x)
    return _out(lx - np.log(lx), phi)


# --------------------------------------------------------------------------
# The heated cone (section 3.1, eqs 46-54)
# --------------------------------------------------------------------------

def xi_star(chi, vc):
    """Dimensionless contact temperature of the cone, ``xi* = W0(chi*vc**2)`` (eq 50).

    Parameters
    ----------
    chi : float or array_like
        ``chi_cone = 2*alpha*G**2*d**2/(lambda*eta0)`` (dimensionless,
        eq 49), finite, >= 0; 0 is no heating.
    vc : float or array_like
        ``vc = c*v0*eta0/(G*d)`` (dimensionless, eq 40), finite, >= 0.

    Returns
    -------
    float or ndarray
        ``xi* = alpha*dT`` (dimensionless), broadcast shape of chi and vc.
    """
    c = _real_values("chi", chi, low=0.0)
    v = _real_values("vc", vc, low=0.0)
    return _out(np.asarray(solve_consistency(c * v**2)), chi, vc)


def vt(chi, vc):
    """Temperature-corrected cone velocity ``vt = vc*exp(-xi*)`` (eq 51).

    Parameters
    ----------
    chi : float or array_like
        ``chi_cone`` (dimensionless, eq 49), finite, >= 0.
    vc : float or array_like
        ``vc`` (dimensionless, eq 40), finite, >= 0.

    Returns
    -------
    float or ndarray
        ``vt`` (dimensionless).  At fixed chi > 0 it rises with vc to its
        maximum ``1/sqrt(e*chi)`` at ``vc = sqrt(e/chi)``
        (:func:`extremal_velocity`) and then falls again.
    """
    c = _real_values("chi", chi, low=0.0)
    v = _real_values("vc", vc, low=0.0)
    xi = np.asarray(solve_consistency(c * v**2))
    return _out(v * np.exp(-xi), chi, vc)


def _mu_over_c(v):
    # eq 46 on a validated array: the rational branch at v = 1 is exactly
    # (4 - 1)/(2 + 1) = 1, so clipping v at 1 gives both branches.
    v = np.minimum(v, 1.0)
    v2 = v * v
    return (4.0 * v - v2) / (2.0 + v2)


def mu_over_c_isothermal(vc):
    """Friction of the rigid cone at constant viscosity, mu/c (eq 46).

    ``mu/c = (4*vc - vc**2)/(2 + vc**2)`` for vc < 1, and 1 for vc >= 1.

    Parameters
    ----------
    vc : float or array_like
        ``vc = c*v0*eta0/(G*d)`` (dimensionless, eq 40), >= 0 (+inf allowed).

    Returns
    -------
    float or ndarray
        mu/c (dimensionless), in [0, 1].
    """
    v = _real_values("vc", vc, low=0.0, allow_inf=True)
    return _out(_mu_over_c(v), vc)


def mu_over_c_heated(chi, vc):
    """Friction of the rigid cone with heating, mu/c (eq 52).

    Eq 46 with vc replaced by ``vt = vc*exp(-xi*)`` (eq 51).  Equal to eq 46
    at chi = 0; never reaches 1 for chi > 1/e (:data:`CHI_CRITICAL`).

    Parameters
    ----------
    chi : float or array_like
        ``chi_cone`` (dimensionless, eq 49), finite, >= 0.
    vc : float or array_like
        ``vc`` (dimensionless, eq 40), finite, >= 0.

    Returns
    -------
    float or ndarray
        mu/c (dimensionless), broadcast shape of chi and vc.
    """
    return _out(_mu_over_c(np.asarray(vt(chi, vc))), chi, vc)


def mu_over_c_temperature(dT, alpha, beta):
    """Friction of the rigid cone against its temperature rise, mu/c (eq 54).

    With ``s = beta*dT*exp(-alpha*dT)`` (= vt**2, by eq 53):
    ``mu/c = (4*sqrt(s) - s)/(2 + s)`` for s < 1, and 1 for s >= 1.
    Neither the slope c nor the speed v0 enters.

    Parameters
    ----------
    dT : float or array_like
        Temperature rise of the contact (K), finite, >= 0.
    alpha : float or array_like
        Viscosity temperature coefficient (1/K), eq 26, finite, >= 0.
    beta : float or array_like
        ``beta = alpha/chi_cone = lambda*eta0/(2*d**2*G**2)`` (1/K),
        finite, >= 0.

    Returns
    -------
    float or ndarray
        mu/c (dimensionless), broadcast shape of the inputs.
    """
    t = _real_values("dT", dT, low=0.0)
    a = _real_values("alpha", alpha, low=0.0)
    b = _real_values("beta", beta, low=0.0)
    s = b * t * np.exp(-a * t)
    return _out(_mu_over_c(np.sqrt(s)), dT, alpha, beta)


def extremal_velocity(chi):
    """The vc at which the heated cone's vt is largest: ``sqrt(e/chi)``.

    There ``xi* = 1`` and ``vt = 1/sqrt(e*chi)``.  docs/model.md section 5: the
    paper prints ``sqrt(exp(-xi*))/chi``; the consistency equation gives
    ``sqrt(e/chi)``.

    Parameters
    ----------
    chi : float or array_like
        ``chi_cone`` (dimensionless, eq 49), finite, > 0.

    Returns
    -------
    float or ndarray
        ``vc_E`` (dimensionless).
    """
    c = _real_values("chi", chi, low=0.0, low_open=True)
    return _out(np.sqrt(math.e / c), chi)


# --------------------------------------------------------------------------
# Material-level groups (section 2.5, eqs 25-26, 49, 65-66)
# --------------------------------------------------------------------------

def alpha_from_halving(dT_half=30.0):
    """alpha from the temperature rise that halves the viscosity: ln 2/dT_half.

    Parameters
    ----------
    dT_half : float or array_like
        Temperature rise (K) with ``eta(dT_half) = eta0/2``; > 0, +inf
        allowed (gives alpha = 0, no heating).  Default 30 K (section 2.5).

    Returns
    -------
    float or ndarray
        alpha (1/K); 0.0231 1/K for 30 K.
    """
    t = _real_values("dT_half", dT_half, low=0.0, low_open=True, allow_inf=True)
    return _out(math.log(2.0) / t, dT_half)


def alpha_from_activation(U0, T0):
    """alpha from an activation energy, ``U0/(kB*T0**2)`` (eq 25).

    Parameters
    ----------
    U0 : float or array_like
        Activation energy (J), finite, >= 0.
    T0 : float or array_like
        Ambient temperature (K), finite, > 0.

    Returns
    -------
    float or ndarray
        alpha (1/K).
    """
    u = _real_values("U0", U0, low=0.0)
    t = _real_values("T0", T0, low=0.0, low_open=True)
    return _out(u / (_BOLTZMANN * t**2), U0, T0)


def thermal_length(conductivity, viscosity, shear_modulus, alpha):
    """Thermal length ``l_t = sqrt(lambda*eta0/(2*alpha*G**2))`` (eq 65).

    Parameters
    ----------
    conductivity : float or array_like
        Thermal conductivity lambda (W/(m K)), > 0 (+inf allowed: no
        heating).
    viscosity : float or array_like
        Ambient viscosity eta0 (Pa s), finite, > 0.
    shear_modulus : float or array_like
        G (Pa), finite, > 0.
    alpha : float or array_like
        Viscosity temperature coefficient (1/K), finite, >= 0 (0: no
        heating, l_t = inf).

    Returns
    -------
    float or ndarray
        l_t (m); ``chi = (h/l_t)**2``.  10.6 h at the paper's values.
    """
    lam = _real_values("conductivity", conductivity, low=0.0, low_open=True, allow_inf=True)
    eta = _real_values("viscosity", viscosity, low=0.0, low_open=True)
    g = _real_values("shear_modulus", shear_modulus, low=0.0, low_open=True)
    a = _real_values("alpha", alpha, low=0.0)
    with np.errstate(divide="ignore"):
        lt = np.sqrt(lam * eta / (2.0 * a * g**2))
    return _out(lt, conductivity, viscosity, shear_modulus, alpha)


def chi_rough(conductivity, viscosity, shear_modulus, alpha, rms_height):
    """Heating parameter ``chi = 2*alpha*G**2*h**2/(lambda*eta0)`` (eqs 49, 66).

    With the RMS roughness h this is the rough-surface chi of eq 66,
    ``(h/l_t)**2``; with the indentation d in place of h it is the cone's
    ``chi_cone`` of eq 49.

    Parameters
    ----------
    conductivity : float or array_like
        Thermal conductivity lambda (W/(m K)), > 0 (+inf allowed: chi = 0).
    viscosity : float or array_like
        Ambient viscosity eta0 (Pa s), finite, > 0.
    shear_modulus : float or array_like
        G (Pa), finite, > 0.
    alpha : float or array_like
        Viscosity temperature coefficient (1/K), finite, >= 0.
    rms_height : float or array_like
        h (m) (or the cone indentation d), finite, >= 0.

    Returns
    -------
    float or ndarray
        chi (dimensionless); 0.00889 at the paper's values.
    """
    lam = _real_values("conductivity", conductivity, low=0.0, low_open=True, allow_inf=True)
    eta = _real_values("viscosity", viscosity, low=0.0, low_open=True)
    g = _real_values("shear_modulus", shear_modulus, low=0.0, low_open=True)
    a = _real_values("alpha", alpha, low=0.0)
    h = _real_values("rms_height", rms_height, low=0.0)
    chi = 2.0 * a * g**2 * h**2 / (lam * eta)
    return _out(chi, conductivity, viscosity, shear_modulus, alpha, rms_height)


def beta(conductivity, viscosity, shear_modulus, indentation):
    """Inverse temperature of the cone, ``beta = lambda*eta0/(2*d**2*G**2)`` (eq 54).

    ``beta = alpha/chi_cone``; independent of the slope c and of v0.

    Parameters
    ----------
    conductivity : float or array_like
        Thermal conductivity lambda (W/(m K)), finite, > 0.
    viscosity : float or array_like
        Ambient viscosity eta0 (Pa s), finite, > 0.
    shear_modulus : float or array_like
        G (Pa), finite, > 0.
    indentation : float or array_like
        d (m), finite, > 0.

    Returns
    -------
    float or ndarray
        beta (1/K).
    """
    lam = _real_values("conductivity", conductivity, low=0.0, low_open=True)
    eta = _real_values("viscosity", viscosity, low=0.0, low_open=True)
    g = _real_values("shear_modulus", shear_modulus, low=0.0, low_open=True)
    d = _real_values("indentation", indentation, low=0.0, low_open=True)
    b = lam * eta / (2.0 * d**2 * g**2)
    return _out(b, conductivity, viscosity, shear_modulus, indentation)
