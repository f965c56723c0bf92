"""Sweep configuration files (TOML): the schema, its checks, and the sweep they give.

The schema has three parts, each extended in one place:

* plain keys (:data:`KEYS`): the self-affine surface (``hurst``, ``n``,
  ``length``, ``rms_height``), ``realizations``, ``seed``, ``heating`` and
  the execution keys ``chunk_size``, ``workers``;
* the grid axes, one key per entry of the axis tables in
  :mod:`pyfric.sweeps._axes` (their bounds are the allowed ranges), of
  which exactly one load and one velocity axis must be given;
* tables (:data:`TABLES`): ``[material]``, read by
  :func:`material_from_table`.  A new table (e.g. ``[surface]``) is one
  more entry: a function ``(table, where) -> (keyword, value)`` of
  :func:`pyfric.sweep`.

Every error is a ValueError that names the file, the key and the allowed
range, raised before anything runs or is written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..material import Material
from ._axes import LOAD_AXES, VELOCITY_AXES

__all__ = ["load_config", "sweep_from_config", "material_from_table", "KEYS", "TABLES"]


@dataclass(frozen=True)
class Field:
    """One key of the schema: its kind and allowed range."""

    kind: str                  # "reals" (a grid), "int", "real" or "choice"
    allowed: str               # shown in the error message
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple = ()
    inf: bool = False          # also accepts the string "inf"


KEYS = {
    "hurst": Field("reals", "in [0, 1]", 0.0, 1.0),
    "n": Field("int", ">= 4", 4),
    "length": Field("real", "> 0 (m)", 0.0, low_open=True),
    "rms_height": Field("real", "> 0 (m)", 0.0, low_open=True),
    "realizations": Field("int", ">= 1", 1),
    "seed": Field("int", ">= 0", 0),
    "heating": Field("choice", "one of 'carried', 'ambient', 'none'",
                     choices=("carried", "ambient", "none")),
    "chunk_size": Field("int", ">= 1", 1),
    "workers": Field("int", ">= 1", 1),
}

MATERIAL_KEYS = {
    "shear_modulus": Field("real", "> 0 (Pa)", 0.0, low_open=True),
    "viscosity": Field("real", ">= 0 (Pa s)", 0.0),
    "conductivity": Field("real", "> 0 (W/(m K)), or \"inf\" for no heating", 0.0,
                          low_open=True, inf=True),
    "alpha": Field("real", ">= 0 (1/K)", 0.0),
    "ambient_temperature": Field("real", "> 0 (K)", 0.0, low_open=True),
}

#: The axis groups: exactly one key of each must be given.
AXIS_GROUPS = (LOAD_AXES, VELOCITY_AXES)


def _axis_fields() -> dict:
    return {key: Field("reals", kind.allowed, kind.low, low_open=kind.low_open)
            for table in AXIS_GROUPS for key, kind in table.items()}


def _is_real(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _grid(value, bad):
    """A TOML grid: a number, a list, or {linspace|logspace = [a, b, count]}."""
    if isinstance(value, dict) and len(value) == 1 and set(value) <= {"linspace", "logspace"}:
        (how, spec), = value.items()
        if not (isinstance(spec, list) and len(spec) == 3 and _is_real(spec[0])
                and _is_real(spec[1]) and isinstance(spec[2], int)
                and not isinstance(spec[2], bool) and spec[2] >= 1):
            what = "[start_exponent, stop_exponent, count]" if how == "logspace" \
                else "[start, stop, count]"
            raise bad(f"{how} must be {what}")
        return getattr(np, how)(spec[0], spec[1], spec[2]).tolist()
    if _is_real(value):
        value = [value]
    if not (isinstance(value, list) and value and all(_is_real(x) for x in value)):
        raise bad(f"expected a number, a non-empty list of numbers or "
                  f"{{linspace|logspace = [a, b, count]}}, got {value!r}")
    return value


def check_value(where, key, value, spec: Field):
    """The validated value of ``key`` (ValueError naming it and the range)."""
    def bad(what):
        return ValueError(f"{where}{key}: {what}; allowed: {spec.allowed}")

    if spec.kind == "choice":
        if value not in spec.choices:
            raise bad(f"got {value!r}")
        return value
    if spec.kind == "reals":
        values = [float(x) for x in _grid(value, bad)]
    elif spec.kind == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            raise bad(f"expected an integer, got {value!r}")
        values = [value]
    elif spec.kind == "real":
        if spec.inf and value == "inf":
            return math.inf
        if not _is_real(value):
            raise bad(f"expected a number, got {value!r}")
        values = [float(value)]
    else:  # pragma: no cover - a schema bug
        raise AssertionError(spec.kind)
    for x in values:
        if not math.isfinite(x) or (spec.low is not None and (
                x < spec.low or (spec.low_open and x == spec.low))) or (
                spec.high is not None and x > spec.high):
            raise bad(f"got {x!r}")
    return values if spec.kind == "reals" else values[0]


def material_from_table(table, where) -> tuple:
    """``[material]``: the keyword ``material`` of :func:`pyfric.sweep`.

    Keys :data:`MATERIAL_KEYS`; ``shear_modulus`` and ``viscosity`` are
    required.  Another material model (e.g. a Prony series, docs/model.md
    section 8) is read here, chosen by its own keys.
    """
    if not isinstance(table, dict):
        raise ValueError(f"{where}material: expected a table [material]")
    values = {}
    for key, value in table.items():
        if key not in MATERIAL_KEYS:
            raise ValueError(f"{where}unknown key 'material.{key}'; allowed keys: "
                             + ", ".join(f"material.{k}" for k in sorted(MATERIAL_KEYS)))
        values[key] = check_value(f"{where}material.", key, value, MATERIAL_KEYS[key])
    missing = {"shear_modulus", "viscosity"} - set(values)
    if missing:
        raise ValueError(f"{where}material: missing key(s) "
                         + ", ".join(f"material.{k}" for k in sorted(missing)))
    return "material", Material(**values)


#: Tables of the file: name -> function (table, where) -> (sweep keyword, value).
TABLES = {"material": material_from_table}


def load_config(path) -> dict:
    """Read and validate a sweep configuration (TOML); keyword arguments for :func:`pyfric.sweep`.

    Top-level keys: ``hurst``, exactly one of ``dbar`` / ``indentation``
    (displacement control, any finite value) / ``fbar`` / ``normal_force``
    (load control, > 0; docs/model.md section 6),
    exactly one of ``v_h`` / ``velocity`` (each a number, a list, or a
    table ``{linspace = [a, b, count]}`` / ``{logspace = [a, b, count]}``
    with exponents of ten), ``n``, ``length``, ``rms_height``,
    ``realizations``, ``seed``, ``heating`` ("carried", "ambient", "none"),
    ``chunk_size``, ``workers`` and a ``[material]`` table with
    ``shear_modulus``, ``viscosity``, ``conductivity`` (or "inf"),
    ``alpha``, ``ambient_temperature`` (default: the paper's material).

    Raises ValueError naming the key and the allowed range.
    """
    import tomllib

    path = Path(path)
    where = f"{path}: "
    try:
        with open(path, "rb") as fh:
            raw = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    fields = {**KEYS, **_axis_fields()}
    out = {}
    for key, value in raw.items():
        if key in TABLES:
            name, parsed = TABLES[key](value, where)
            out[name] = parsed
        elif key in fields:
            out[key] = check_value(where, key, value, fields[key])
        else:
            raise ValueError(f"{where}unknown key {key!r}; allowed keys: "
                             + ", ".join(sorted([*fields, *TABLES])))
    if "hurst" not in out:
        raise ValueError(f"{where}missing key 'hurst' (values in [0, 1])")
    for group in AXIS_GROUPS:
        if sum(key in out for key in group) != 1:
            raise ValueError(f"{where}give exactly one of the keys "
                             + " and ".join(repr(k) for k in group))
    if out.get("heating") == "none":
        out["heating"] = None
    return out


def sweep_from_config(path, **overrides):
    """:func:`pyfric.sweep` with the keyword arguments of a TOML file (see :func:`load_config`)."""
    from ._sweep import sweep

    kwargs = load_config(path)
    kwargs.update({k: v for k, v in overrides.items() if v is not None})
    return sweep(**kwargs)
