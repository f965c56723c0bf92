"""One chunk of a sweep: one surface x a block of realizations (runs on a worker).

A chunk needs nothing but the :class:`~._spec.Spec` and its indices: the
surface source gives the profiles (:mod:`._surfaces`), the load axis the
solver (:mod:`._axes`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["run_chunk", "chunks", "default_chunk_size"]


def run_chunk(spec, ih: int, r0: int, r1: int) -> dict:
    """Per-realization outputs of realizations r0 .. r1-1 of surface ih.

    Returns ``{name: array (r1 - r0, n_load, n_velocity)}`` for every name
    of ``spec.outputs``.
    """
    load, velocity = spec.si_axes(ih)
    profiles = spec.surface.profiles(ih, spec.seed, r0, r1)
    dx = spec.surface.dx
    solve = spec.load.solve
    heating = None if spec.heating == "none" else spec.heating
    outputs = spec.outputs
    out = {name: np.empty((r1 - r0, load.size, velocity.size)) for name in outputs}
    for j in range(r1 - r0):
        res = solve(profiles[j], dx, load, velocity, spec.material, heating,
                    periodic=spec.surface.periodic)
        for name, (attr, _, _) in outputs.items():
            out[name][j] = getattr(res, attr)
    return out


def chunks(spec, chunk_size: int):
    """Every chunk (ih, r0, r1), in a fixed order."""
    return [
        (ih, r0, min(r0 + chunk_size, spec.realizations))
        for ih in range(spec.surface.size)
        for r0 in range(0, spec.realizations, chunk_size)
    ]


def default_chunk_size(spec, parallelism: int) -> int:
    # Enough chunks per worker to balance the load (>= 8 each), few enough
    # that the per-chunk overhead (pickling, one synthesis) stays small.
    per_surface = max(1, math.ceil(8 * parallelism / spec.surface.size))
    return max(1, min(spec.realizations, math.ceil(spec.realizations / per_surface), 50))
