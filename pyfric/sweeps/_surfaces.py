"""Surface sources of a sweep: where the rigid profiles come from.

A sweep's outer dimension is a list of *surfaces* (today: one Hurst
exponent each), and each surface gives any block of its realizations on
demand, so that a chunk (one surface x a block of realizations) can be
computed anywhere from the spec alone.  A source is a frozen, picklable
dataclass with

``dim``
    the name of the outer Dataset dimension (``"hurst"``);
``size``, ``n``, ``length``, ``dx``, ``rms_height``
    number of surfaces, sites per profile, profile length L = n dx and site
    spacing in m, and the RMS height h in m that dimensionless indentations
    dbar = d/h (and loads fbar = F_N/(4 G L h)) refer to (one value for the
    whole source);
``rms_slope(i)``
    the slope gradz of surface i that normalises mu and converts vH;
``profiles(i, seed, r0, r1)``
    realizations r0 .. r1-1 of surface i, shape (r1 - r0, n); realization
    r must not depend on r0 or r1 (the sweep is bit-identical whatever its
    chunks);
``canonical()``, ``coords()``, ``attrs()``
    what enters the checkpoint hash, the coordinates along ``dim``, and
    the Dataset attributes that describe the source.

A new source (a measured topography, a spectrum: docs/model.md section 7)
is one more class here with the same members, and a parser for its
``[surface]`` table in :mod:`pyfric.sweeps.config`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

__all__ = ["SelfAffineSurface"]


def _hexes(xs):
    return [float(x).hex() for x in xs]


@dataclass(frozen=True)
class SelfAffineSurface:
    """Synthesized self-affine profiles, one surface per Hurst exponent.

    docs/model.md section 2: random phases from child r of the seed's
    SeedSequence for realization r, rescaled to RMS height h; every
    surface of one sweep uses the same seed.
    """

    hurst: tuple
    n: int
    length: float
    rms_height: float

    dim: ClassVar[str] = "hurst"

    @property
    def size(self) -> int:
        return len(self.hurst)

    @property
    def dx(self) -> float:
        return self.length / self.n

    def rms_slope(self, i) -> float:
        """Ensemble gradz of surface i (discrete eq 14, :func:`rms_slope_exact`)."""
        from ..surface import rms_slope_exact

        return rms_slope_exact(self.n, self.length, self.rms_height, self.hurst[i])

    def profiles(self, i, seed, r0, r1) -> np.ndarray:
        from ..surface import self_affine

        return self_affine(self.n, self.length, self.rms_height, self.hurst[i],
                           realizations=r1 - r0, seed=seed, first_realization=r0)

    def canonical(self) -> dict:
        # The keys of the original flat sweep spec: checkpoints written
        # before the sweep became a package keep their hash.
        return {"hurst": _hexes(self.hurst), "n": self.n,
                "length": float(self.length).hex(),
                "rms_height": float(self.rms_height).hex()}

    def coords(self) -> dict:
        gradz = np.array([self.rms_slope(i) for i in range(self.size)])
        return {
            "hurst": ("hurst", np.asarray(self.hurst),
                      {"units": "1", "long_name": "Hurst exponent H"}),
            "gradz": ("hurst", gradz, {"units": "1", "long_name":
                      "ensemble RMS slope, discrete eq 14 (rms_slope_exact)"}),
        }

    def attrs(self) -> dict:
        return {
            "n": self.n,
            "length": self.length,
            "length_units": "m",
            "rms_height": self.rms_height,
            "rms_height_units": "m",
            "dx": self.dx,
            "surface_model": "docs/model.md section 2 (random phases, rescaled to RMS h)",
        }
