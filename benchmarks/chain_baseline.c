/* Baseline for the chain benchmark: the same one-pass steady state as
 * fortran/pyfric_chain.f90, written as the straightforward scalar loop --
 * one (d, v) case at a time, the decay factor hoisted out of the site loop.
 * Compiled by bench_chain.py in the same run as it measures. */
#include <math.h>

void chain_scalar(int n, const double *z0, const double *slope, double dx,
                  int nd, const double *d, int nv, const double *v,
                  double shear_modulus, double viscosity,
                  double *fn, double *fxs, double *nc)
{
    int i0 = 0;
    for (int i = 1; i < n; ++i)
        if (z0[i] < z0[i0]) i0 = i;
    double k = 4.0 * shear_modulus * dx;
    for (int b = 0; b < nv; ++b) {
        double ratio = viscosity * v[b] / (shear_modulus * dx);
        double decay = ratio > 0.0 ? exp(-1.0 / ratio) : 0.0;
        for (int a = 0; a < nd; ++a) {
            double g0 = d[a] - z0[i0];
            double w = g0 > 0.0 ? g0 : 0.0;
            double sn = 0.0, sx = 0.0, sc = 0.0;
            for (int step = 1; step <= n; ++step) {
                int i = (i0 - step + n) % n;
                double g = d[a] - z0[i];
                double wf = w * decay;
                if (g > wf) {
                    double f = k * (g + ratio * (g - w));
                    if (f < 0.0) f = 0.0;
                    sn += f;
                    sx += f * slope[i];
                    sc += 1.0;
                    w = g;
                } else {
                    w = wf;
                }
            }
            fn[a + nd * b] = sn;
            fxs[a + nd * b] = sx;
            nc[a + nd * b] = sc;
        }
    }
}

/* The same loop with the SSE flush-to-zero and denormals-are-zero bits set,
 * as the Fortran kernel runs: it shows how much of the speed-up comes from
 * avoiding subnormal arithmetic and how much from the lane layout.  On
 * processors without SSE control it is the plain loop. */
#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

void chain_scalar_ftz(int n, const double *z0, const double *slope, double dx,
                      int nd, const double *d, int nv, const double *v,
                      double shear_modulus, double viscosity,
                      double *fn, double *fxs, double *nc)
{
#if defined(__SSE2__)
    unsigned int saved = _mm_getcsr();
    _mm_setcsr(saved | 0x8040u); /* FTZ (bit 15) and DAZ (bit 6) */
#endif
    chain_scalar(n, z0, slope, dx, nd, d, nv, v, shear_modulus, viscosity,
                 fn, fxs, nc);
#if defined(__SSE2__)
    _mm_setcsr(saved);
#endif
}
