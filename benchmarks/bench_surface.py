"""Surface synthesis: Fortran/FFTW kernel against the pure-NumPy reference.

Both are given the same phases, so the comparison is of the synthesis
alone (amplitudes, phases -> spectrum, inverse FFT, rescaling).  Target
(issue 2): at least 3x faster than NumPy at N = 5000, R = 200.
"""

from _timing import best_time, row

from pyfric import surface
from reference import synthesize_numpy


def main():
    print("surface synthesis (time per realization)")
    for n, r in ((5000, 200), (2**20, 4)):
        theta = surface.phases(n, r, seed=1)
        t_f = best_time(lambda: surface.synthesize_from_phases(n, 1.0, 0.7, theta))
        t_np = best_time(lambda: synthesize_numpy(n, 1.0, 0.7, theta))
        row(f"N = {n}, R = {r}: Fortran/FFTW", t_f / r * 1e6, "us")
        row(f"N = {n}, R = {r}: NumPy reference", t_np / r * 1e6, "us")
        row(f"N = {n}, R = {r}: speed-up" + (" (target >= 3)" if n == 5000 else ""), t_np / t_f, "x")
    t_ph = best_time(lambda: surface.phases(5000, 200, seed=1))
    row("N = 5000, R = 200: phase generation (SeedSequence/PCG64)", t_ph / 200 * 1e6, "us")


if __name__ == "__main__":
    main()
