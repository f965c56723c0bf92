"""The grid axes of a sweep: which quantity labels them, and how it becomes SI.

Every sweep runs on a grid *load x velocity* for each surface and
realization.  Each of the two axes is given in exactly one *kind*, and the
two tables below are the only place that knows the kinds:

:data:`LOAD_AXES`
    ``dbar`` (d/h) and ``indentation`` (d in m), both solved under
    displacement control by :func:`pyfric.contact.steady_state`.
:data:`VELOCITY_AXES`
    ``v_h`` (eta0 v0 gradz/(G h)) and ``velocity`` (v0 in m/s).

An entry's ``key`` is the keyword of :func:`pyfric.sweep` and the key of
the TOML file; its bounds make both the validation and the TOML schema;
``to_si`` gives the values handed to the solver for one surface;
``companions`` the other labellings stored beside the dimension (d beside
dbar, v0 beside v_h).  A load axis also names its ``solve`` function and
any per-realization ``outputs`` it adds (a load-controlled axis, fbar or
normal_force of docs/model.md section 6, is one :class:`LoadAxis` entry
whose solver finds the indentation and reports it as an output).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .. import _validate as _v

__all__ = ["AxisKind", "LoadAxis", "LOAD_AXES", "VELOCITY_AXES", "pick_axis",
           "D_ATTRS", "DBAR_ATTRS", "V0_ATTRS", "VH_ATTRS"]


@dataclass(frozen=True, kw_only=True)
class AxisKind:
    """One way of giving a grid axis (see the module docstring)."""

    key: str
    dim: str
    units: str
    long_name: str
    #: (values, spec, i) -> the SI values of surface i handed to the solver.
    to_si: Callable
    #: (values, spec) -> {name: (dims, array, attrs)}: the other labellings.
    companions: Callable
    #: Allowed values: >= low (> low if low_open); None: any finite value.
    low: float | None = 0.0
    low_open: bool = False

    @property
    def allowed(self) -> str:
        if self.low is None:
            text = "any finite value"
        else:
            text = f"{'>' if self.low_open else '>='} {self.low:g}"
        return text if self.units == "1" else f"{text} ({self.units})"

    def check(self, values) -> np.ndarray:
        """Validated 1-D float64 values (ValueError naming the key and range)."""
        arr = np.atleast_1d(np.asarray(values, dtype=np.float64))
        arr = _v.real_array(self.key, arr, ndim=1, low=self.low, low_open=self.low_open)
        if arr.size == 0:
            raise ValueError(f"{self.key} must have at least one value")
        return np.ascontiguousarray(arr)

    def coordinate(self, values) -> tuple:
        return (self.dim, np.asarray(values), {"units": self.units,
                                               "long_name": self.long_name})


@dataclass(frozen=True, kw_only=True)
class LoadAxis(AxisKind):
    """A load axis: also how to solve for one profile, and what else it reports."""

    #: (profile, dx, load_si, velocity_si, material, heating, periodic=True) ->
    #: SteadyState; periodic is the surface source's (False for measured traces).
    solve: Callable
    #: Extra per-realization outputs: name -> (SteadyState attribute, units, long name).
    outputs: dict = field(default_factory=dict)


# --------------------------------------------------------------------------
# Load axes (displacement control)
# --------------------------------------------------------------------------

def _solve_at_indentation(profile, dx, indentation, velocity, material, heating,
                          periodic=True):
    from ..contact import steady_state
    from ..prony import PronyMaterial

    if isinstance(material, PronyMaterial):  # NaN where no periodic steady state exists
        from ..prony_load import steady_state_or_nan
        return steady_state_or_nan(profile, dx, indentation, velocity, material,
                                   periodic=periodic)
    return steady_state(profile, dx, indentation, velocity, material, heating=heating,
                        periodic=periodic)


D_ATTRS = {"units": "m", "long_name": "indentation d"}
DBAR_ATTRS = {"units": "1", "long_name": "indentation d/h"}

LOAD_AXES = {
    "dbar": LoadAxis(
        key="dbar", dim="dbar", **DBAR_ATTRS,
        to_si=lambda values, spec, i: np.asarray(values) * spec.surface.rms_height,
        companions=lambda values, spec: {
            "d": ("dbar", np.asarray(values) * spec.surface.rms_height, dict(D_ATTRS))},
        solve=_solve_at_indentation,
    ),
    "indentation": LoadAxis(
        key="indentation", dim="d", **D_ATTRS,
        to_si=lambda values, spec, i: np.asarray(values),
        companions=lambda values, spec: {
            "dbar": ("d", np.asarray(values) / spec.surface.rms_height, dict(DBAR_ATTRS))},
        solve=_solve_at_indentation,
    ),
}

# --------------------------------------------------------------------------
# Velocity axes
# --------------------------------------------------------------------------

V0_ATTRS = {"units": "m/s", "long_name": "sliding speed v0"}
VH_ATTRS = {"units": "1", "long_name": "dimensionless velocity eta0 v0 gradz/(G h)"}


def _v0_of_v_h(values, spec, i):
    # vH converts through the ensemble gradz of surface i: every
    # realization of one surface sits on the same SI grid.
    return spec.material.velocity(np.asarray(values), spec.surface.rms_height,
                                  spec.surface.rms_slope(i))


def _v_h_of_v0(values, spec, i):
    return spec.material.dimensionless_velocity(np.asarray(values), spec.surface.rms_height,
                                                spec.surface.rms_slope(i))


def _per_surface(name, convert, dim, attrs):
    def companions(values, spec):
        rows = np.stack([convert(values, spec, i) for i in range(spec.surface.size)])
        return {name: ((spec.surface.dim, dim), rows, dict(attrs))}
    return companions


def _v_h_beside_v0(values, spec):
    # A Prony material has no single relaxation time, so no v_h
    # (docs/model.md section 8): v0 alone labels its velocity axis.
    if not hasattr(spec.material, "dimensionless_velocity"):
        return {}
    return _per_surface("v_h", _v_h_of_v0, "v0", VH_ATTRS)(values, spec)


VELOCITY_AXES = {
    "v_h": AxisKind(
        key="v_h", dim="v_h", **VH_ATTRS, to_si=_v0_of_v_h,
        companions=_per_surface("v0", _v0_of_v_h, "v_h", V0_ATTRS),
    ),
    "velocity": AxisKind(
        key="velocity", dim="v0", **V0_ATTRS,
        to_si=lambda values, spec, i: np.asarray(values),
        companions=_v_h_beside_v0,
    ),
}


def pick_axis(table: dict, given: dict, what: str):
    """(key, validated values) of the one axis kind given (not None) in ``given``."""
    chosen = [key for key in table if given.get(key) is not None]
    if len(chosen) != 1:
        names = [f"{table[k].key} ({table[k].long_name})" for k in table]
        raise ValueError(f"give exactly one {what} axis: " + ", or ".join(names))
    key = chosen[0]
    return key, table[key].check(given[key])
