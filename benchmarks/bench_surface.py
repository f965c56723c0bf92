"""Surface synthesis: Fortran/FFTW kernel against the pure-NumPy reference.

Self-affine: both are given the same phases, so the comparison is of the
synthesis alone (amplitudes, phases -> spectrum, inverse FFT, rescaling).
Target (issue 2): at least 3x faster than NumPy at N = 5000, R = 200.

From a tabulated spectrum (issue 11): surface.from_spectrum end to end
(log-log interpolation of the table, phases, Fortran/FFTW) against the
same steps in NumPy (the same phases, numpy.fft.irfft).
"""

import numpy as np
from _timing import best_time, row

from pyfric import surface
from reference import synthesize_numpy
from reference_spectra import loglog_table, synthesize_amplitudes_numpy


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

    print("from_spectrum, tabulated spectrum (time per realization, phases included)")
    table_q = np.geomspace(1e2, 1e7, 40)
    table_c = 1e-20 * (table_q / 1e4) ** -2.4 / (1 + (1e3 / table_q) ** 2)
    for n, r, length in ((5000, 200, 0.01), (2**20, 4, 0.01)):
        def numpy_reference():
            q = 2 * np.pi / length * np.arange(1, n // 2 + 1)
            amp = np.sqrt(loglog_table(table_q, table_c, q) * 2 * np.pi / length)
            return synthesize_amplitudes_numpy(n, amp, surface.phases(n, r, seed=1))

        t_f = best_time(lambda: surface.from_spectrum((table_q, table_c), n, length, realizations=r, seed=1))
        t_np = best_time(numpy_reference)
        row(f"N = {n}, R = {r}: from_spectrum (Fortran/FFTW)", t_f / r * 1e6, "us")
        row(f"N = {n}, R = {r}: NumPy reference", t_np / r * 1e6, "us")
        row(f"N = {n}, R = {r}: speed-up", t_np / t_f, "x")


if __name__ == "__main__":
    main()
