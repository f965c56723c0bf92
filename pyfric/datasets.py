"""Measured data shipped with pyfric, in SI units and kelvin.

The files live in ``pyfric/data/`` with their provenance and licence
(``pyfric/data/README.md``): a polymer's DMA master curve and its
time-temperature shift factors, from NREL's pyvisco (BSD-3-Clause,
Copyright 2021 Alliance for Sustainable Energy, LLC).
"""

from __future__ import annotations

from importlib import resources

import numpy as np

__all__ = ["dma_master_curve", "dma_shift_factors", "DMA_REFERENCE_TEMPERATURE"]

#: Reference temperature of the bundled master curve: -5 degrees C, in K.
DMA_REFERENCE_TEMPERATURE = 273.15 - 5.0


def _read(name):
    # Two header lines (names, units); the shift file starts with a BOM.
    with resources.files("pyfric").joinpath("data", name).open("r", encoding="utf-8-sig") as fh:
        return np.loadtxt(fh, delimiter=",", skiprows=2)


def dma_master_curve():
    """The DMA master curve at -5 degrees C (:data:`DMA_REFERENCE_TEMPERATURE`).

    Returns
    -------
    frequency : ndarray
        Hz (not rad/s), 206 points over 26 decades (1e-12 to 1e14 Hz).
    storage, loss : ndarray
        Young's storage and loss moduli E', E'' in Pa (the file is in MPa).
        Pass ``modulus="young"`` to :meth:`pyfric.PronyMaterial.fit`.
    """
    data = _read("dma_master_curve.csv")
    return data[:, 0], data[:, 1] * 1e6, data[:, 2] * 1e6


def dma_shift_factors():
    """The master curve's measured shift factors.

    Returns
    -------
    temperature : ndarray
        K (the file is in degrees C; converted with + 273.15), decreasing
        from 373.15 K.
    log10_aT : ndarray
        log10 a_T, 0 at :data:`DMA_REFERENCE_TEMPERATURE`.
    """
    data = _read("dma_shift_factors.csv")
    return data[:, 0] + 273.15, data[:, 1]
