"""Prony (generalized Maxwell) chain against the isothermal Kelvin kernel.

Both on the 32 x 64 (d x v) grid of bench_chain, N = 5000, in the same
run.  The material has 10 Maxwell arms one decade apart (1e-7 to 100 s,
G_k = G_inf = 1 MPa), so that every speed of the grid (dt = 1e-7 to 1 s)
meets fast, slow and frozen arms.  Target (issue 12): the exact periodic
steady state at most 20x the Kelvin kernel.  Also reported: one pass per
case (the single-asperity mode, no fixed point), to tell the cost of a
pass from the number of Newton passes.
"""

import numpy as np
from _timing import best_time, row

from pyfric import Material, PronyMaterial, contact, prony_contact, surface
from pyfric._kernels import prony_grid


def main():
    n, nd, nv = 5000, 32, 64
    length, h = 0.01, 0.5e-6
    dx = length / n
    z0 = surface.self_affine(n, length, h, 0.7, seed=7)[0]
    d = np.geomspace(0.005, 50, nd) * h
    v = np.geomspace(2e-6, 20.0, nv)
    updates = n * nd * nv
    arms = 10
    rubber = PronyMaterial(1e6, np.full(arms, 1e6), np.logspace(-7, 2, arms))

    t_kelvin = best_time(lambda: contact.steady_state(z0, dx, d, v, Material(10e6, 1e4)),
                         repeat=5)
    t_prony = best_time(lambda: contact.steady_state(z0, dx, d, v, rubber), repeat=3)
    t_pass = best_time(lambda: contact.steady_state(z0, dx, d, v, rubber, periodic=False),
                       repeat=3)
    passes = prony_grid(z0=z0, dx=dx, periodic=1, d=d, v=v,
                        **prony_contact._check(rubber, None, True))[4]

    print(f"Prony chain, {arms} arms ({nd} x {nv} grid, N = {n}, single thread)")
    row("Kelvin kernel, isothermal (baseline)", t_kelvin / updates * 1e9, "ns/site update")
    row("Prony steady state", t_prony / updates * 1e9, "ns/site update")
    row("Prony steady state, per arm", t_prony / updates / arms * 1e9, "ns/site update/arm")
    row("ratio to the Kelvin kernel (target <= 20)", t_prony / t_kelvin, "x")
    row("Newton passes per case, mean", float(passes.mean()), "passes")
    row("Newton passes per case, max", float(passes.max()), "passes")
    row("one pass per case (single-asperity mode)", t_pass / updates * 1e9, "ns/site update")
    row("one pass, ratio to the Kelvin kernel", t_pass / t_kelvin, "x")


if __name__ == "__main__":
    main()
