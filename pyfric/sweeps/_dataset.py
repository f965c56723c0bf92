"""Labelled results: the sweep's :class:`xarray.Dataset`, one steady state's, netCDF.

The sweep's Dataset has the dimensions surface (``hurst`` or ``surface``) x
``realization`` x load x velocity; :func:`steady_state_dataset` labels a
single :class:`pyfric.contact.SteadyState` with the same variable and
coordinate names (without the surface and realization dimensions), so
that one case and a sweep read alike.
"""

from __future__ import annotations

import warnings
from dataclasses import fields, is_dataclass

import numpy as np

from .._files import atomic_path
from ._axes import DBAR_ATTRS, FBAR_ATTRS, LOAD_AXES, VELOCITY_AXES, VH_ATTRS
from ._spec import HEATED_OUTPUTS, OUTPUTS

__all__ = ["assemble", "save", "steady_state_dataset", "material_attrs"]


def material_attrs(material, rms_height=None) -> dict:
    """Dataset attributes describing the material: ``material_<field>``, and
    chi at the RMS height h (eq 65) when h is known.

    netCDF attributes are numbers, strings or lists of numbers: a tuple
    field (a Prony material's moduli and relaxation times) becomes a list,
    a shift factor its repr (``material_shift``, "none" without one), and
    a non-Kelvin material is named in ``material_class``; fields left out
    of equality (a fit's report) are left out.
    """
    out = {}
    for f in fields(material):
        if not f.compare:
            continue
        value = getattr(material, f.name)
        if isinstance(value, tuple):
            value = [float(x) for x in value]
        elif value is None or is_dataclass(value):
            value = "none" if value is None else repr(value)
        out[f"material_{f.name}"] = value
    if type(material).__name__ != "Material":
        out["material_class"] = type(material).__name__
    out["material_has_heating"] = int(material.has_heating)
    if rms_height is not None and hasattr(material, "chi"):
        out["chi"] = material.chi(rms_height)
    return out


def _chain_model(material) -> dict:
    """The title's chain and the model section it follows."""
    if type(material).__name__ == "PronyMaterial":
        return {"chain": "generalized Maxwell (Prony) chain",
                "model": "docs/model.md section 8 (exact periodic steady state, the fixed "
                         "point of one pass)"}
    return {"chain": "Kelvin chain",
            "model": "docs/model.md section 3 (exact one-pass periodic steady state)"}


def _mean_and_sem(a, axis):
    # Variables that are NaN without contact are averaged over the
    # realizations in contact; the others (forces, fraction) over all.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN slices
        mean = np.nanmean(a, axis=axis)
        k = np.isfinite(a).sum(axis=axis)
        sem = np.nanstd(a, axis=axis, ddof=1) / np.sqrt(np.maximum(k, 1))
    return mean, np.where(k > 1, sem, np.nan)


def assemble(spec, full: dict):
    """The sweep's Dataset from the per-realization arrays ``full[name]``."""
    import xarray as xr

    from .. import __version__

    surface, load, velocity = spec.surface, spec.load, spec.velocity
    coords = dict(surface.coords())
    coords["realization"] = ("realization", np.arange(spec.realizations, dtype=np.int64),
                             {"long_name": "realization index (child of the root SeedSequence)"})
    for kind, values in ((load, spec.load_values), (velocity, spec.velocity_values)):
        coords[kind.dim] = kind.coordinate(values)
        coords.update(kind.companions(values, spec))

    grid = (surface.dim, load.dim, velocity.dim)
    dims = (surface.dim, "realization", load.dim, velocity.dim)
    data = {}
    for name, (_, units, long_name) in spec.outputs.items():
        a = full[name]
        if name in load.flags:  # a boolean per realization, and its count
            count_name, count_long_name = load.flags[name]
            flag = a > 0.5
            data[name] = (dims, flag, {"units": units, "long_name": long_name})
            data[count_name] = (grid, flag.sum(axis=1).astype(np.int64),
                                {"units": "1", "long_name": count_long_name})
            continue
        mean, sem = _mean_and_sem(a, axis=1)
        data[name] = (dims, a, {"units": units, "long_name": long_name})
        data[f"{name}_mean"] = (grid, mean, {"units": units,
                                             "long_name": f"ensemble mean of {name}"})
        data[f"{name}_sem"] = (grid, sem, {"units": units, "long_name":
                                           f"standard error of the ensemble mean of {name}"})
    count = (full["contact_fraction"] > 0).sum(axis=1)
    data["n_contact"] = (grid, count.astype(np.int64),
                         {"units": "1", "long_name": "realizations in contact"})

    chain = _chain_model(spec.material)
    attrs = {
        "title": f"pyfric parameter sweep: steady sliding of a {chain['chain']} on "
                 "rough profiles",
        "pyfric_version": __version__,
        **surface.attrs(),
        "realizations": spec.realizations,
        "seed": spec.seed if spec.seed < 2**63 else str(spec.seed),
        "heating": spec.heating,
        "load_axis": load.dim,
        "control": load.control,
        "velocity_axis": velocity.dim,
        **material_attrs(spec.material, surface.rms_height),
        "sweep_hash": spec.digest(),
        "chain_model": chain["model"],
    }
    return xr.Dataset(data_vars=data, coords=coords, attrs=attrs)


def save(ds, path) -> None:
    """Write a sweep's Dataset as netCDF-4 (h5netcdf), atomically.

    Load it back with ``xarray.open_dataset(path, engine="h5netcdf")``.
    """
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")


def steady_state_dataset(state, *, rms_height=None, rms_slope=None, material=None):
    """A :class:`~pyfric.contact.SteadyState` labelled like a sweep on SI axes.

    See :meth:`pyfric.contact.SteadyState.to_dataset`.
    """
    import xarray as xr

    from .. import __version__
    from .._validate import real

    # Labelled on the SI axes the state was solved on: d (m) under
    # displacement control, the requested F_N (N) under load control
    # (docs/model.md section 6), where the d found is a variable.
    load_control = getattr(state, "control", "displacement") == "load"
    v_kind = VELOCITY_AXES["velocity"]
    if load_control:
        l_kind = LOAD_AXES["normal_force"]
        axis = np.asarray(state.requested_normal_force, dtype=np.float64)
    else:
        l_kind = LOAD_AXES["indentation"]
        axis = np.asarray(state.indentation, dtype=np.float64)
    v0 = np.asarray(state.velocity, dtype=np.float64)
    coords = {l_kind.dim: l_kind.coordinate(axis), v_kind.dim: v_kind.coordinate(v0)}
    chain = _chain_model(material)
    attrs = {"title": f"pyfric steady state: steady sliding of a {chain['chain']} on one profile",
             "pyfric_version": __version__, "n": state.n_sites, "dx": state.dx,
             "heating": state.heating, "control": l_kind.control}
    h = gradz = None
    if rms_height is not None:
        h = real("rms_height", rms_height, low=0.0, low_open=True)
        if not load_control:
            coords["dbar"] = (l_kind.dim, axis / h, dict(DBAR_ATTRS))
        attrs.update(rms_height=h, rms_height_units="m")
    if rms_slope is not None:
        gradz = real("rms_slope", rms_slope, low=0.0, low_open=True)
        coords["gradz"] = ((), gradz, {"units": "1", "long_name": "RMS slope gradz (eq 14)"})
    if material is not None:
        from ..contact import _check_material
        from ..prony import PronyMaterial

        if not isinstance(material, PronyMaterial):  # no single time: no v_h
            material = _check_material(material)
        attrs.update(material_attrs(material, h))
        if h is not None and gradz is not None and not isinstance(material, PronyMaterial):
            coords["v_h"] = (v_kind.dim, material.dimensionless_velocity(v0, h, gradz),
                             dict(VH_ATTRS))
        if h is not None and load_control and hasattr(material, "shear_modulus"):
            # fbar = F_N / (4 G L h), L = n dx; a Prony material has no single G
            scale = 4.0 * material.shear_modulus * state.n_sites * state.dx * h
            coords["fbar"] = (l_kind.dim, axis / scale, dict(FBAR_ATTRS))
    outputs = {**OUTPUTS, **(HEATED_OUTPUTS if state.heating != "none" else {}),
               **l_kind.outputs}
    data = {}
    for name, (attr, units, long_name) in outputs.items():
        value = np.asarray(getattr(state, attr))
        if name in l_kind.flags:
            value = value.astype(bool)
        data[name] = ((l_kind.dim, v_kind.dim), value,
                      {"units": units, "long_name": long_name})
    return xr.Dataset(data_vars=data, coords=coords, attrs=attrs)
