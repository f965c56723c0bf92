"""The paper's closed-form estimates of mu on rough surfaces (section 3.4).

All return mu (or mu/gradz where the name says so) for arrays that
broadcast.  ``gradz_cont`` is the RMS slope over contact sites (eq 23),
``gradz`` the discrete eq 14 slope of the whole profile.
"""

from __future__ import annotations

import numpy as np

__all__ = ["eq61", "eq62", "eq63", "eq64", "PLATEAU_COEFFICIENT"]

#: Plateau mu/gradz_cont of eq 59 (sqrt 2); eq 64 rounds it to 1.4.
PLATEAU_COEFFICIENT = np.sqrt(2.0)


def eq61(viscosity, velocity, shear_modulus, rms_height, gradz_cont):
    """Small indentation, low speed (d << h): mu = eta v0 gradz_cont^2 / (G h)."""
    return viscosity * velocity * gradz_cont**2 / (shear_modulus * rms_height)


def eq62(viscosity, velocity, shear_modulus, indentation, gradz_cont):
    """Large indentation, low speed (d >> h, nearly full contact): mu = eta v0 gradz_cont^2 / (G d)."""
    return viscosity * velocity * gradz_cont**2 / (shear_modulus * indentation)


def eq63(viscosity, velocity, shear_modulus, rms_height, indentation, gradz_cont):
    """Interpolation of eq 59, 61 and 62: mu = [(sqrt2 gc)^-2 + eq61^-2 + eq62^-2]^(-1/2)."""
    with np.errstate(divide="ignore"):
        terms = (
            (PLATEAU_COEFFICIENT * gradz_cont) ** -2.0
            + eq61(viscosity, velocity, shear_modulus, rms_height, gradz_cont) ** -2.0
            + eq62(viscosity, velocity, shear_modulus, indentation, gradz_cont) ** -2.0
        )
        return terms**-0.5


def eq64(v_h, dbar, plateau=1.4, low_speed=1.15):
    """mu/gradz of eq 64: [plateau^-2 + (1.15 vH)^-2 + (vH/dbar)^-2]^(-1/2).

    ``v_h`` = eta0 v0 gradz/(G h), ``dbar`` = d/h.  The constants 1.4 and
    1.15 are the paper's fits; eq 69 is the same form with plateau 1.16 and
    the temperature-corrected velocity.
    """
    v_h = np.asarray(v_h, dtype=float)
    dbar = np.asarray(dbar, dtype=float)
    with np.errstate(divide="ignore"):
        terms = plateau**-2.0 + (low_speed * v_h) ** -2.0 + (v_h / dbar) ** -2.0
        return terms**-0.5
