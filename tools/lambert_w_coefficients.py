"""Print the coefficient tables of fortran/pyfric_thermal.f90 (Lambert W).

usage: python tools/lambert_w_coefficients.py

Three tables, derived as the module header describes:

- SMALL: Taylor coefficients of W(x)/x = exp(-W(x)) about x = 0, exact
  rationals from Lagrange inversion, [x^k] W(x)/x = (-(k+1))^k / (k+1)!.
- GUESS: a polynomial in s = (t - c)/h, t = ln(x), approximating W(e^t) on
  [ln SMALL_MAX, GUESS_T_MAX] (weighted Chebyshev least squares against
  scipy.special.lambertw; it only starts the correction, so its error, a
  few 1e-3, sets the number of correction terms, not the result).
- LOG2: a cubic c1 f + c2 f^2 + c3 f^3 for log2(1 + f), 0 <= f < 1 (least
  squares; about 1.3e-3 at worst): the rough ln(x) from the bits of x that
  feeds GUESS.
- ALPHA: the correction u = sum_k alpha_k(r) omega^k solving
  u - r (u - ln(1 + u)) = omega (the log form of the consistency equation
  about a guess a, r = 1/(1 + a)), by Lagrange inversion; alpha_k is a
  polynomial in r with rational coefficients.

Only numpy and scipy are needed (for GUESS); the rest is exact arithmetic.
"""

from fractions import Fraction
from math import factorial, log

import numpy as np
from numpy.polynomial import chebyshev
from scipy.special import lambertw

SMALL_MAX = 1.0 / 64.0  # keep in step with the Fortran module
SMALL_DEGREE = 10
GUESS_T_MAX = 8.0
GUESS_DEGREE = 9
ALPHA_TERMS = 6


def small_table():
    return [Fraction((-(k + 1)) ** k, factorial(k + 1)) for k in range(SMALL_DEGREE + 1)]


def guess_table():
    t0, t1 = log(SMALL_MAX), GUESS_T_MAX
    t = np.linspace(t0, t1, 40001)
    y = lambertw(np.exp(t)).real
    half, centre = (t1 - t0) / 2, (t1 + t0) / 2
    c = chebyshev.chebfit((t - centre) / half, y, GUESS_DEGREE, w=1 / y)
    return chebyshev.cheb2poly(c), centre, half


def log2_cubic():
    f = np.linspace(0.0, 1.0, 10001)
    basis = np.stack([f, f**2, f**3], axis=1)
    c = np.linalg.lstsq(basis, np.log2(1 + f), rcond=None)[0]
    return c, np.max(np.abs(basis @ c - np.log2(1 + f)))


def alpha_table(terms):
    """alpha_k(r), k = 1..terms, as lists of Fractions (coefficients of r^j)."""

    def padd(p, q):
        n = max(len(p), len(q))
        return [(p[i] if i < len(p) else 0) + (q[i] if i < len(q) else 0) for i in range(n)]

    def pmul(p, q):
        out = [Fraction(0)] * (len(p) + len(q) - 1)
        for i, a in enumerate(p):
            for j, b in enumerate(q):
                out[i + j] += a * b
        return out

    def smul(a, b):  # series in u truncated at u^terms, coefficients polynomials in r
        out = [[Fraction(0)] for _ in range(terms + 1)]
        for i in range(terms + 1):
            for j in range(terms + 1 - i):
                out[i + j] = padd(out[i + j], pmul(a[i], b[j]))
        return out

    one = [[Fraction(1)]] + [[Fraction(0)] for _ in range(terms)]
    # u / G(u) = 1 / (1 - h(u)),  h(u) = r (u/2 - u^2/3 + u^3/4 - ...)
    h = [[Fraction(0)]] + [[Fraction(0), Fraction((-1) ** (m + 1), m + 1)]
                           for m in range(1, terms + 1)]
    phi, power = one, one
    for _ in range(terms):
        power = smul(power, h)
        phi = [padd(a, b) for a, b in zip(phi, power)]
    alpha, power = [], one
    for k in range(1, terms + 1):
        power = smul(power, phi)
        c = [x / k for x in power[k - 1]]
        while len(c) > 1 and c[-1] == 0:
            c.pop()
        alpha.append(c)
    return alpha


def fortran(x):
    """A double-precision Fortran literal that reads back as float(x) exactly."""
    return f"{float(x)!r}_dp"


def main():
    print(f"! exp(-W(x)) = W(x)/x, x^0 .. x^{SMALL_DEGREE}")
    print(", ".join(fortran(a) for a in small_table()))
    g, centre, half = guess_table()
    print(f"! guess: s = (t - {centre!r}) / {half!r}, s^0 .. s^{GUESS_DEGREE}")
    print(", ".join(fortran(a) for a in g))
    c, err = log2_cubic()
    print(f"! log2(1 + f) ~ c1 f + c2 f^2 + c3 f^3 (max error {err:.2g})")
    print(", ".join(f"{x:.8g}_dp" for x in c))
    for k, c in enumerate(alpha_table(ALPHA_TERMS), start=1):
        print(f"! alpha_{k}(r): " + ", ".join(str(x) for x in c))


if __name__ == "__main__":
    main()
