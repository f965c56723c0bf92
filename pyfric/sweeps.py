"""Parameter sweeps at scale: labelled, resumable, parallel (issue 5).

:func:`sweep` runs the steady state of the Kelvin chain (docs/model.md section 3)
over a grid Hurst exponent x indentation x velocity x realization and
returns an :class:`xarray.Dataset` with every per-realization result and the
ensemble mean and standard error over realizations.

* Axes are either SI (``indentation`` d in m, ``velocity`` v0 in m/s) or
  dimensionless (``dbar = d/h``, ``v_h = eta0 v0 gradz / (G h)``).
  Dimensionless axes convert through the *ensemble* gradz of docs/model.md
  section 2, :func:`pyfric.surface.rms_slope_exact`, one value per Hurst
  exponent, so every realization of one H sits on the same SI grid.
* The work is cut into chunks, one Hurst value x a block of realizations,
  that run on any :class:`concurrent.futures.Executor` (a local process
  pool with all cores by default) or on a Dask ``distributed.Client``.
  Realization r always comes from child r of the seed's SeedSequence, and
  the reduction over realizations runs once, in the calling process, on the
  assembled per-realization arrays: the Dataset is bit-identical whatever
  the executor, the chunk size or the number of workers.
* With ``checkpoint=DIR`` every finished chunk is written atomically (a
  temporary file, then ``os.replace``); started again with the same
  arguments, the sweep computes only the chunks that are missing.  A file
  ``sweep.json`` in the directory holds a hash of the arguments, so that two
  different sweeps never mix.

``pyfric sweep CONFIG.toml --out FILE.nc`` is the command-line front end
(see :func:`load_config` for the TOML keys).
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import math
import os
import sys
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import _validate as _v
from ._files import atomic_path, atomic_write
from .material import PAPER_MATERIAL, Material

__all__ = [
    "sweep",
    "SweepStats",
    "SerialExecutor",
    "load_config",
    "save",
    "sweep_from_config",
]

#: Per-realization output variables: name -> (SteadyState field, units, long name).
_OUTPUTS = {
    "mu": ("mu", "1", "friction coefficient F_x/F_N (eq 21); NaN without contact"),
    "F_N": ("normal_force", "N", "normal force (1-D substitute model)"),
    "F_x": ("tangential_force", "N", "tangential force |sum f_i slope_i| (eq 20)"),
    "contact_fraction": ("contact_fraction", "1", "N_cont/N = L_cont/L (eq 22)"),
    "gradz_cont": ("contact_rms_slope", "1",
                   "RMS slope over contact sites (eq 23); NaN without contact"),
}
#: Added when the material heats (docs/model.md section 4).
_HEATED_OUTPUTS = {
    "mean_dT": ("mean_temperature_rise", "K",
                "mean flash temperature rise over contact sites; NaN without contact"),
    "max_dT": ("max_temperature_rise", "K",
               "largest flash temperature rise; NaN without contact"),
}

_CHECKPOINT_META = "sweep.json"
_FORMAT = 1


# --------------------------------------------------------------------------
# Executors
# --------------------------------------------------------------------------

class SerialExecutor(cf.Executor):
    """A :class:`concurrent.futures.Executor` that runs each task at submit.

    For debugging and for ``workers=1``: no process start-up, no pickling.
    """

    def submit(self, fn, /, *args, **kwargs):
        future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            future.set_exception(exc)
        return future


def _process_pool(workers):
    import multiprocessing as mp

    # forkserver with pyfric preloaded: workers start by forking a process
    # that has already imported numpy and the kernels (fast), without
    # forking the caller's threads (tqdm's monitor, Dask, ...).
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(["pyfric.sweeps"])
    else:  # pragma: no cover - Windows, macOS without forkserver
        ctx = mp.get_context("spawn")
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx)


def _in_flight(pool, todo: int) -> int:
    """How many chunks to keep submitted at once."""
    if isinstance(pool, SerialExecutor):
        return 1
    workers = getattr(pool, "_max_workers", None)  # Process/ThreadPoolExecutor
    if isinstance(workers, int) and workers > 0:
        return 2 * workers
    return todo  # e.g. Dask: its scheduler queues and balances


def _resolve_executor(executor, workers):
    """(executor, owned): owned executors are shut down by :func:`sweep`."""
    if executor is not None:
        if hasattr(executor, "get_executor") and not isinstance(executor, cf.Executor):
            return executor.get_executor(), False  # a dask.distributed Client
        if not isinstance(executor, cf.Executor):
            raise ValueError(
                "executor must be a concurrent.futures.Executor or a "
                f"dask.distributed Client, got {type(executor).__name__}"
            )
        return executor, False
    if workers is None:
        workers = os.cpu_count() or 1
    workers = _v.integer("workers", workers, minimum=1)
    if workers == 1:
        return SerialExecutor(), True
    return _process_pool(workers), True


# --------------------------------------------------------------------------
# The sweep's specification (everything that determines the result)
# --------------------------------------------------------------------------

def _axis(name, values, *, low=0.0, low_open=False):
    arr = np.atleast_1d(np.asarray(values, dtype=np.float64))
    arr = _v.real_array(name, arr, ndim=1, low=low)
    if arr.size == 0:
        raise ValueError(f"{name} must have at least one value")
    if low_open and np.any(arr <= low):
        raise ValueError(f"{name} must be > {low}")
    return np.ascontiguousarray(arr)


def _seed_value(seed):
    if seed is None:
        return int(np.random.SeedSequence().entropy)
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed}")
    return int(seed)


@dataclass(frozen=True)
class _Spec:
    hurst: tuple
    d_kind: str          # "dbar" or "d"
    d_values: tuple
    v_kind: str          # "v_h" or "v0"
    v_values: tuple
    material: Material
    heating: str         # "carried", "ambient" or "none"
    n: int
    length: float
    rms_height: float
    realizations: int
    seed: int

    def canonical(self) -> dict:
        def hexes(xs):
            return [float(x).hex() for x in xs]

        out = asdict(self)
        out["hurst"] = hexes(self.hurst)
        out["d_values"] = hexes(self.d_values)
        out["v_values"] = hexes(self.v_values)
        out["length"] = float(self.length).hex()
        out["rms_height"] = float(self.rms_height).hex()
        out["material"] = {k: float(v).hex() for k, v in asdict(self.material).items()}
        out["seed"] = str(self.seed)
        return out

    def digest(self) -> str:
        from . import __version__

        payload = {"format": _FORMAT, "pyfric": __version__, "spec": self.canonical()}
        text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    @property
    def heated(self) -> bool:
        return self.heating != "none"

    @property
    def outputs(self) -> dict:
        return {**_OUTPUTS, **(_HEATED_OUTPUTS if self.heated else {})}

    def gradz(self, hurst) -> float:
        from .surface import rms_slope_exact

        return rms_slope_exact(self.n, self.length, self.rms_height, hurst)

    def si_axes(self, hurst):
        """(d in m, v0 in m/s) for one Hurst exponent."""
        d = np.asarray(self.d_values)
        v = np.asarray(self.v_values)
        if self.d_kind == "dbar":
            d = d * self.rms_height
        if self.v_kind == "v_h":
            v = self.material.velocity(v, self.rms_height, self.gradz(hurst))
        return d, v


def _make_spec(hurst, dbar, indentation, v_h, velocity, material, heating, n,
               length, rms_height, realizations, seed) -> _Spec:
    from .contact import _check_heating, _check_material

    material = _check_material(material)
    if (dbar is None) == (indentation is None):
        raise ValueError("give exactly one of dbar (d/h) and indentation (d in m)")
    if (v_h is None) == (velocity is None):
        raise ValueError("give exactly one of v_h (dimensionless) and velocity (v0 in m/s)")
    hurst = _axis("hurst", hurst)
    if np.any(hurst > 1.0):
        raise ValueError(f"hurst must be in [0, 1], got {hurst.tolist()}")
    d_kind, d_values = ("dbar", _axis("dbar", dbar)) if dbar is not None else (
        "d", _axis("indentation", indentation))
    v_kind, v_values = ("v_h", _axis("v_h", v_h)) if v_h is not None else (
        "v0", _axis("velocity", velocity))
    n = _v.integer("n", n, minimum=4)
    length = _v.real("length", length, low=0.0, low_open=True)
    rms_height = _v.real("rms_height", rms_height, low=0.0, low_open=True)
    realizations = _v.integer("realizations", realizations, minimum=1)
    if v_kind == "v_h" and material.viscosity == 0.0:
        raise ValueError("material.viscosity must be > 0 for dimensionless velocities v_h")
    return _Spec(
        hurst=tuple(hurst.tolist()), d_kind=d_kind, d_values=tuple(d_values.tolist()),
        v_kind=v_kind, v_values=tuple(v_values.tolist()), material=material,
        heating=_check_heating(heating, material), n=n, length=length,
        rms_height=rms_height, realizations=realizations, seed=_seed_value(seed),
    )


# --------------------------------------------------------------------------
# One chunk: one Hurst value x a block of realizations (runs on a worker)
# --------------------------------------------------------------------------

def _run_chunk(spec: _Spec, ih: int, r0: int, r1: int) -> dict:
    from .contact import steady_state
    from .surface import self_affine

    hurst = spec.hurst[ih]
    d, v = spec.si_axes(hurst)
    dx = spec.length / spec.n
    z = self_affine(spec.n, spec.length, spec.rms_height, hurst,
                    realizations=r1 - r0, seed=spec.seed, first_realization=r0)
    heating = None if spec.heating == "none" else spec.heating
    outputs = spec.outputs
    out = {name: np.empty((r1 - r0, d.size, v.size)) for name in outputs}
    for j in range(r1 - r0):
        res = steady_state(z[j], dx, d, v, spec.material, heating=heating)
        for name, (attr, _, _) in outputs.items():
            out[name][j] = getattr(res, attr)
    return out


def _chunks(spec: _Spec, chunk_size: int):
    """Every chunk (ih, r0, r1), in a fixed order."""
    return [
        (ih, r0, min(r0 + chunk_size, spec.realizations))
        for ih in range(len(spec.hurst))
        for r0 in range(0, spec.realizations, chunk_size)
    ]


def _default_chunk_size(spec: _Spec, workers_hint: int) -> int:
    # Enough chunks per worker to balance the load (>= 8 each), few enough
    # that the per-chunk overhead (pickling, one synthesis) stays small.
    per_h = max(1, math.ceil(8 * workers_hint / len(spec.hurst)))
    return max(1, min(spec.realizations, math.ceil(spec.realizations / per_h), 50))


# --------------------------------------------------------------------------
# Checkpoints
# --------------------------------------------------------------------------

def _chunk_name(ih, r0, r1) -> str:
    return f"chunk-h{ih:04d}-r{r0:07d}-{r1:07d}.npz"


class _Checkpoint:
    def __init__(self, directory, spec: _Spec):
        self.dir = Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.digest = spec.digest()
        meta = self.dir / _CHECKPOINT_META
        if meta.exists():
            try:
                stored = json.loads(meta.read_text())["digest"]
            except (ValueError, KeyError, TypeError):
                raise ValueError(
                    f"checkpoint directory {self.dir} has an unreadable {_CHECKPOINT_META}; "
                    "remove it or choose another directory"
                ) from None
            if stored != self.digest:
                raise ValueError(
                    f"checkpoint directory {self.dir} holds a different sweep "
                    f"(arguments hash {stored[:12]}, this sweep {self.digest[:12]}); "
                    "choose another directory"
                )
        else:
            payload = {"digest": self.digest, "spec": spec.canonical()}
            atomic_write(meta, lambda fh: fh.write(
                json.dumps(payload, indent=1, sort_keys=True).encode()))

    def load(self, ih, r0, r1, names, shape):
        path = self.dir / _chunk_name(ih, r0, r1)
        if not path.exists():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                if str(data["digest"]) != self.digest:
                    return None
                out = {name: np.array(data[name]) for name in names}
        except Exception:  # noqa: BLE001 - unreadable: recompute
            return None
        if any(a.shape != shape for a in out.values()):
            return None
        return out

    def save(self, ih, r0, r1, result):
        path = self.dir / _chunk_name(ih, r0, r1)
        atomic_write(path, lambda fh: np.savez(fh, digest=np.array(self.digest), **result))


# --------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------

@dataclass
class SweepStats:
    """What a :func:`sweep` call did (``return_stats=True``)."""

    chunks: int = 0
    computed: int = 0
    from_checkpoint: int = 0
    wall_time: float = 0.0
    computed_chunks: list = field(default_factory=list)


def _progress_enabled(progress) -> bool:
    if progress is None:
        try:
            return sys.stderr.isatty()
        except (AttributeError, ValueError):
            return False
    return bool(progress)


def sweep(
    *,
    hurst,
    dbar=None,
    v_h=None,
    indentation=None,
    velocity=None,
    material: Material = PAPER_MATERIAL,
    heating=None,
    n: int = 5000,
    length: float = 0.01,
    rms_height: float = 0.5e-6,
    realizations: int = 200,
    seed=0,
    executor=None,
    workers: int | None = None,
    chunk_size: int | None = None,
    checkpoint=None,
    progress=None,
    return_stats: bool = False,
):
    """Steady-state friction over Hurst x indentation x velocity x realization.

    Parameters
    ----------
    hurst : float or array_like
        Hurst exponents H in [0, 1].
    dbar, indentation : array_like
        Exactly one: dimensionless indentation d/h (>= 0) or d in m (>= 0).
    v_h, velocity : array_like
        Exactly one: vH = eta0 v0 gradz/(G h) (>= 0) or v0 in m/s (>= 0).
        vH converts to v0 with the ensemble gradz of each H
        (:func:`pyfric.surface.rms_slope_exact`), so v0 depends on H.
    material : Material
        Default :data:`pyfric.PAPER_MATERIAL` (which heats).  Pass
        ``Material(10e6, 1e4)`` for the isothermal model.
    heating : None, "carried" or "ambient"
        Free relaxation of heated material (docs/model.md section 4); ignored
        without heating.  None means "carried".
    n, length, rms_height : int, float, float
        Surface: N sites (>= 4), L in m (> 0), RMS height h in m (> 0).
        Paper values 5000, 0.01 m, 0.5 um.
    realizations : int
        R realizations per Hurst value (>= 1).
    seed : int or None
        Root seed (>= 0); realization r comes from its child r.  None draws
        fresh entropy (recorded in the Dataset's attrs).
    executor : concurrent.futures.Executor or distributed.Client, optional
        Where the chunks run.  Default: a process pool of ``workers``
        processes (all cores), or in-process when ``workers == 1``.
    workers : int, optional
        Size of the default process pool (ignored with ``executor``).
    chunk_size : int, optional
        Realizations per chunk (default: about eight chunks per worker, at
        most 50 realizations).  The result does not depend on it.
    checkpoint : path, optional
        Directory for finished chunks; a sweep started again with the same
        arguments computes only the missing ones.
    progress : bool or None
        tqdm progress bar on stderr; None (default) shows it only when
        stderr is a terminal.
    return_stats : bool
        Also return a :class:`SweepStats`.

    Returns
    -------
    xarray.Dataset (and SweepStats if ``return_stats``)
        Dimensions ``hurst``, ``dbar`` or ``d``, ``v_h`` or ``v0``,
        ``realization``.  Per-realization variables mu, F_N, F_x,
        contact_fraction, gradz_cont (and mean_dT, max_dT when heated);
        for each, ``<name>_mean`` and ``<name>_sem`` over realizations,
        ignoring NaN (no contact), and ``n_contact``, the number of
        realizations in contact.  Coordinates carry units in their attrs;
        the Dataset's attrs hold every input, the seed, the heating mode and
        the pyfric version.
    """
    start = time.perf_counter()
    spec = _make_spec(hurst, dbar, indentation, v_h, velocity, material, heating,
                      n, length, rms_height, realizations, seed)
    names = list(spec.outputs)
    nd, nv = len(spec.d_values), len(spec.v_values)
    if chunk_size is None:
        hint = workers if workers is not None else (os.cpu_count() or 1)
        chunk_size = _default_chunk_size(spec, hint if executor is None else 2 * hint)
    chunk_size = _v.integer("chunk_size", chunk_size, minimum=1)
    chunks = _chunks(spec, chunk_size)
    store = _Checkpoint(checkpoint, spec) if checkpoint is not None else None

    # Per-realization arrays, filled chunk by chunk; reduced once at the end.
    full = {name: np.full((len(spec.hurst), spec.realizations, nd, nv), np.nan)
            for name in names}
    stats = SweepStats(chunks=len(chunks))

    def place(chunk, result):
        ih, r0, r1 = chunk
        for name in names:
            full[name][ih, r0:r1] = result[name]

    todo = []
    for chunk in chunks:
        cached = None if store is None else store.load(
            *chunk, names, (chunk[2] - chunk[1], nd, nv))
        if cached is None:
            todo.append(chunk)
        else:
            place(chunk, cached)
            stats.from_checkpoint += 1

    from tqdm.auto import tqdm

    bar = tqdm(total=len(spec.hurst) * spec.realizations, unit="realization",
               desc="pyfric sweep", disable=not _progress_enabled(progress),
               file=sys.stderr, smoothing=0.1)
    bar.update(sum(r1 - r0 for _, r0, r1 in chunks) - sum(r1 - r0 for _, r0, r1 in todo))
    if todo:
        pool, owned = _resolve_executor(executor, workers)
        try:
            # A bounded number of chunks in flight: each finished chunk is
            # checkpointed as soon as it is done (with the in-process
            # executor, right after it ran), and results do not pile up.
            window = _in_flight(pool, len(todo))
            queue = iter(todo)
            running = {}
            for chunk in queue:
                running[pool.submit(_run_chunk, spec, *chunk)] = chunk
                if len(running) >= window:
                    break
            while running:
                finished, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
                for future in finished:
                    chunk = running.pop(future)
                    result = future.result()
                    if store is not None:
                        store.save(*chunk, result)
                    place(chunk, result)
                    stats.computed += 1
                    stats.computed_chunks.append(chunk)
                    bar.update(chunk[2] - chunk[1])
                for chunk in queue:
                    running[pool.submit(_run_chunk, spec, *chunk)] = chunk
                    if len(running) >= window:
                        break
        except BaseException:
            if owned:
                pool.shutdown(wait=False, cancel_futures=True)
                owned = False
            raise
        finally:
            bar.close()
            if owned:
                pool.shutdown(wait=True)
    else:
        bar.close()

    ds = _dataset(spec, full, chunk_size)
    stats.wall_time = time.perf_counter() - start
    return (ds, stats) if return_stats else ds


def _dataset(spec: _Spec, full: dict, chunk_size: int):
    import xarray as xr

    from . import __version__

    hurst = np.asarray(spec.hurst)
    gradz = np.array([spec.gradz(h) for h in spec.hurst])
    d_dim = spec.d_kind
    v_dim = spec.v_kind
    d_vals = np.asarray(spec.d_values)
    v_vals = np.asarray(spec.v_values)
    m = spec.material
    h = spec.rms_height

    coords = {
        "hurst": ("hurst", hurst, {"units": "1", "long_name": "Hurst exponent H"}),
        "realization": ("realization", np.arange(spec.realizations, dtype=np.int64),
                        {"long_name": "realization index (child of the root SeedSequence)"}),
        "gradz": ("hurst", gradz, {"units": "1", "long_name":
                  "ensemble RMS slope, discrete eq 14 (rms_slope_exact)"}),
    }
    if d_dim == "dbar":
        coords["dbar"] = ("dbar", d_vals, {"units": "1", "long_name": "indentation d/h"})
        coords["d"] = ("dbar", d_vals * h, {"units": "m", "long_name": "indentation d"})
    else:
        coords["d"] = ("d", d_vals, {"units": "m", "long_name": "indentation d"})
        coords["dbar"] = ("d", d_vals / h, {"units": "1", "long_name": "indentation d/h"})
    if v_dim == "v_h":
        v0 = np.stack([spec.si_axes(x)[1] for x in spec.hurst])
        coords["v_h"] = ("v_h", v_vals, {"units": "1", "long_name":
                         "dimensionless velocity eta0 v0 gradz/(G h)"})
        coords["v0"] = (("hurst", "v_h"), v0, {"units": "m/s", "long_name": "sliding speed v0"})
    else:
        vh = np.stack([m.dimensionless_velocity(v_vals, h, g) for g in gradz])
        coords["v0"] = ("v0", v_vals, {"units": "m/s", "long_name": "sliding speed v0"})
        coords["v_h"] = (("hurst", "v0"), vh, {"units": "1", "long_name":
                         "dimensionless velocity eta0 v0 gradz/(G h)"})

    dims = ("hurst", "realization", d_dim, v_dim)
    data = {}
    count = (full["contact_fraction"] > 0).sum(axis=1)
    for name, (_, units, long_name) in spec.outputs.items():
        a = full[name]
        # Variables that are NaN without contact are averaged over the
        # realizations in contact; the others (forces, fraction) over all.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN slices
            mean = np.nanmean(a, axis=1)
            k = np.isfinite(a).sum(axis=1)
            sem = np.nanstd(a, axis=1, ddof=1) / np.sqrt(np.maximum(k, 1))
        sem = np.where(k > 1, sem, np.nan)
        data[name] = (dims, a, {"units": units, "long_name": long_name})
        data[f"{name}_mean"] = (("hurst", d_dim, v_dim), mean,
                                {"units": units, "long_name": f"ensemble mean of {name}"})
        data[f"{name}_sem"] = (("hurst", d_dim, v_dim), sem,
                               {"units": units, "long_name":
                                f"standard error of the ensemble mean of {name}"})
    data["n_contact"] = (("hurst", d_dim, v_dim), count.astype(np.int64),
                         {"units": "1", "long_name": "realizations in contact"})

    attrs = {
        "title": "pyfric parameter sweep: steady sliding of a Kelvin chain on self-affine profiles",
        "pyfric_version": __version__,
        "n": spec.n,
        "length": spec.length,
        "length_units": "m",
        "rms_height": spec.rms_height,
        "rms_height_units": "m",
        "dx": spec.length / spec.n,
        "realizations": spec.realizations,
        "seed": spec.seed if spec.seed < 2**63 else str(spec.seed),
        "heating": spec.heating,
        "indentation_axis": d_dim,
        "velocity_axis": v_dim,
        "material_shear_modulus": m.shear_modulus,
        "material_viscosity": m.viscosity,
        "material_conductivity": m.conductivity,
        "material_alpha": m.alpha,
        "material_ambient_temperature": m.ambient_temperature,
        "material_has_heating": int(m.has_heating),
        "chi": m.chi(spec.rms_height),
        "sweep_hash": spec.digest(),
        "surface_model": "docs/model.md section 2 (random phases, rescaled to RMS h)",
        "chain_model": "docs/model.md section 3 (exact one-pass periodic steady state)",
    }
    return xr.Dataset(data_vars=data, coords=coords, attrs=attrs)


# --------------------------------------------------------------------------
# Configuration files and the command line
# --------------------------------------------------------------------------

# key -> (kind, constraint text); kinds checked by _check_key.
_CONFIG_KEYS = {
    "hurst": ("reals", "in [0, 1]"),
    "dbar": ("reals", ">= 0"),
    "indentation": ("reals", ">= 0 (m)"),
    "v_h": ("reals", ">= 0"),
    "velocity": ("reals", ">= 0 (m/s)"),
    "n": ("int", ">= 4"),
    "length": ("real", "> 0 (m)"),
    "rms_height": ("real", "> 0 (m)"),
    "realizations": ("int", ">= 1"),
    "seed": ("int", ">= 0"),
    "heating": ("str", "one of 'carried', 'ambient', 'none'"),
    "chunk_size": ("int", ">= 1"),
    "workers": ("int", ">= 1"),
    "material": ("table", "a table of material keys"),
}
_MATERIAL_KEYS = {
    "shear_modulus": ("real", "> 0 (Pa)"),
    "viscosity": ("real", ">= 0 (Pa s)"),
    "conductivity": ("real", "> 0 (W/(m K)), or \"inf\" for no heating"),
    "alpha": ("real", ">= 0 (1/K)"),
    "ambient_temperature": ("real", "> 0 (K)"),
}
_BOUNDS = {
    "hurst": (0.0, 1.0, False), "dbar": (0.0, None, False),
    "indentation": (0.0, None, False), "v_h": (0.0, None, False),
    "velocity": (0.0, None, False), "n": (4, None, False),
    "length": (0.0, None, True), "rms_height": (0.0, None, True),
    "realizations": (1, None, False), "seed": (0, None, False),
    "chunk_size": (1, None, False), "workers": (1, None, False),
    "shear_modulus": (0.0, None, True), "viscosity": (0.0, None, False),
    "conductivity": (0.0, None, True), "alpha": (0.0, None, False),
    "ambient_temperature": (0.0, None, True),
}


def _is_real(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _check_key(where, key, value, kind, allowed):
    def bad(what):
        return ValueError(f"{where}{key}: {what}; allowed: {allowed}")

    if kind == "reals":
        if isinstance(value, dict) and "logspace" in value and len(value) == 1:
            spec = value["logspace"]
            if not (isinstance(spec, list) and len(spec) == 3 and _is_real(spec[0])
                    and _is_real(spec[1]) and isinstance(spec[2], int)
                    and not isinstance(spec[2], bool) and spec[2] >= 1):
                raise bad("logspace must be [start_exponent, stop_exponent, count]")
            value = np.logspace(spec[0], spec[1], spec[2]).tolist()
        elif isinstance(value, dict) and "linspace" in value and len(value) == 1:
            spec = value["linspace"]
            if not (isinstance(spec, list) and len(spec) == 3 and _is_real(spec[0])
                    and _is_real(spec[1]) and isinstance(spec[2], int)
                    and not isinstance(spec[2], bool) and spec[2] >= 1):
                raise bad("linspace must be [start, stop, count]")
            value = np.linspace(spec[0], spec[1], spec[2]).tolist()
        elif _is_real(value):
            value = [value]
        if not (isinstance(value, list) and value and all(_is_real(x) for x in value)):
            raise bad(f"expected a number, a non-empty list of numbers or "
                      f"{{linspace|logspace = [a, b, count]}}, got {value!r}")
        values = [float(x) for x in value]
    elif kind == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            raise bad(f"expected an integer, got {value!r}")
        values = [value]
    elif kind == "real":
        if key == "conductivity" and value == "inf":
            return math.inf
        if not _is_real(value):
            raise bad(f"expected a number, got {value!r}")
        values = [float(value)]
    elif kind == "str":
        if value not in ("carried", "ambient", "none"):
            raise bad(f"got {value!r}")
        return value
    else:
        raise AssertionError(kind)
    low, high, low_open = _BOUNDS[key]
    for x in values:
        if not math.isfinite(x) or x < low or (low_open and x == low) or (
                high is not None and x > high):
            raise bad(f"got {x!r}")
    return values if kind == "reals" else values[0]


def load_config(path) -> dict:
    """Read and validate a sweep configuration (TOML); keyword arguments for :func:`sweep`.

    Top-level keys: ``hurst``, exactly one of ``dbar`` / ``indentation``,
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
    try:
        with open(path, "rb") as fh:
            raw = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    out = {}
    for key, value in raw.items():
        if key not in _CONFIG_KEYS:
            raise ValueError(f"{path}: unknown key {key!r}; allowed keys: "
                             + ", ".join(sorted(_CONFIG_KEYS)))
        kind, allowed = _CONFIG_KEYS[key]
        if kind == "table":
            if not isinstance(value, dict):
                raise ValueError(f"{path}: material: expected a table [material]")
            mat = {}
            for mkey, mvalue in value.items():
                if mkey not in _MATERIAL_KEYS:
                    raise ValueError(f"{path}: unknown key 'material.{mkey}'; allowed keys: "
                                     + ", ".join(f"material.{k}" for k in sorted(_MATERIAL_KEYS)))
                mkind, mallowed = _MATERIAL_KEYS[mkey]
                mat[mkey] = _check_key(f"{path}: material.", mkey, mvalue, mkind, mallowed)
            missing = {"shear_modulus", "viscosity"} - set(mat)
            if missing:
                raise ValueError(f"{path}: material: missing key(s) "
                                 + ", ".join(f"material.{k}" for k in sorted(missing)))
            out["material"] = Material(**mat)
        else:
            out[key] = _check_key(f"{path}: ", key, value, kind, allowed)
    if "hurst" not in out:
        raise ValueError(f"{path}: missing key 'hurst' (values in [0, 1])")
    for a, b in (("dbar", "indentation"), ("v_h", "velocity")):
        if (a in out) == (b in out):
            raise ValueError(f"{path}: give exactly one of the keys {a!r} and {b!r}")
    if out.get("heating") == "none":
        out["heating"] = None
    return out


def save(ds, path) -> None:
    """Write a sweep's Dataset as netCDF-4 (h5netcdf), atomically.

    Load it back with ``xarray.open_dataset(path, engine="h5netcdf")``.
    """
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")


def sweep_from_config(path, **overrides):
    """:func:`sweep` with the keyword arguments of a TOML file (see :func:`load_config`)."""
    kwargs = load_config(path)
    kwargs.update({k: v for k, v in overrides.items() if v is not None})
    return sweep(**kwargs)


def _run_cli(args) -> int:
    out = Path(args.out)
    kwargs = load_config(args.config)  # validates before anything is written
    if args.workers is not None:
        kwargs["workers"] = _v.integer("--workers", args.workers, minimum=1)
    if not out.parent.exists():
        raise FileNotFoundError(f"output directory {out.parent} does not exist")
    ds, stats = sweep(**kwargs, checkpoint=args.checkpoint,
                      progress=False if args.no_progress else None, return_stats=True)
    save(ds, out)
    print(f"pyfric sweep: {stats.chunks} chunks ({stats.computed} computed, "
          f"{stats.from_checkpoint} from checkpoint) in {stats.wall_time:.1f} s; "
          f"wrote {out}", file=sys.stderr)
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a parameter sweep from a TOML file and save it as netCDF",
        description=(
            "Steady-state friction over Hurst exponent x indentation x velocity x "
            "realization, as configured in CONFIG.toml (keys: hurst, dbar or "
            "indentation, v_h or velocity, n, length, rms_height, realizations, "
            "seed, heating, chunk_size, workers, [material]). Writes an "
            "xarray/netCDF (h5netcdf) file with per-realization results, the "
            "ensemble mean and standard error."
        ),
    )
    p.add_argument("config", metavar="CONFIG.toml", help="sweep parameters (TOML)")
    p.add_argument("--out", required=True, metavar="FILE.nc", help="netCDF file to write")
    p.add_argument("--checkpoint", metavar="DIR",
                   help="directory of finished chunks; rerun to resume a killed sweep")
    p.add_argument("--workers", type=int, metavar="N",
                   help="worker processes (default: all cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=_run_cli)
