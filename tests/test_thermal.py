"""Temperature: consistency solver and heated cone (issue 4, docs/model.md section 4)."""

import math

import numpy as np
import pytest
from scipy.constants import k as KB
from scipy.special import lambertw

from pyfric import thermal
from pyfric._kernels import thermal_solve

PAPER = dict(conductivity=0.013, viscosity=1e4, shear_modulus=10e6)
H = 0.5e-6
RTOL_SOLVER = 1e-15


# --------------------------------------------------------------------------
# The solver
# --------------------------------------------------------------------------

def _max_rel_err(phi):
    xi = thermal.solve_consistency(phi)
    ref = lambertw(phi).real
    return np.max(np.abs(xi - ref) / ref)


def test_solver_matches_scipy_over_logspace():
    phi = np.logspace(-300, 300, 600_001)
    assert _max_rel_err(phi) <= RTOL_SOLVER


def test_solver_matches_scipy_where_guess_is_worst_and_near_one():
    # The starting guess is least accurate for phi of order 1-100 and the
    # correction has the most to do there; sample it densely.
    phi = np.concatenate([np.linspace(1e-6, 50.0, 500_001), np.logspace(-8, 8, 200_001)])
    assert _max_rel_err(phi) <= RTOL_SOLVER


@pytest.mark.parametrize("edge", [1 / 32, math.exp(8.0)])
def test_solver_across_its_region_edges(edge):
    # the Taylor series ends at phi = 1/32 and the polynomial guess at
    # ln(phi) = 8 (pyfric_thermal.f90): both sides agree with scipy, and
    # the result stays monotone across
    phi = np.linspace(edge * (1 - 1e-3), edge * (1 + 1e-3), 200_001)
    assert _max_rel_err(phi) <= RTOL_SOLVER
    assert np.all(np.diff(thermal.solve_consistency(phi)) >= 0)


def test_solver_value_independent_of_its_neighbours():
    # values are solved in blocks, each region only where a block needs it:
    # a value must give the same bits among small, large or special values
    # and at any position
    rng = np.random.default_rng(7)
    probe = 10.0 ** rng.uniform(-6, 6, 64)
    alone = np.array([thermal.solve_consistency(p) for p in probe])
    for fill in (0.0, 1e-9, 3.0, 1e12, np.inf):
        for offset in (0, 1, 5, 31, 100, 127):
            arr = np.full(offset + probe.size + 7, fill)
            arr[offset:offset + probe.size] = probe
            assert np.array_equal(thermal.solve_consistency(arr)[offset:offset + probe.size], alone)


def test_solver_random_log_uniform_including_extremes():
    rng = np.random.default_rng(2024)
    phi = 10.0 ** rng.uniform(-307, 308, 1_000_000)
    phi = np.concatenate([phi, [np.finfo(float).max, np.finfo(float).tiny, 5e-324, 1e-310]])
    assert _max_rel_err(phi) <= RTOL_SOLVER


def test_solver_residual_independent_of_scipy():
    # xi*exp(xi) = phi, checked in long double where numpy has it.
    phi = np.logspace(-30, 30, 10_001)
    xi = thermal.solve_consistency(phi).astype(np.longdouble)
    residual = xi * np.exp(xi) / phi.astype(np.longdouble) - 1
    # a 1-ulp error in xi gives a (1 + xi)-ulp residual
    bound = 2.5 * np.finfo(float).eps * (1 + xi)
    assert np.all(np.abs(residual) <= bound)


def test_special_values_exact():
    xi = thermal.solve_consistency(np.array([0.0, np.inf, np.nan, 1.0, -0.0]))
    assert xi[0] == 0.0 and not np.signbit(xi[0])
    assert xi[1] == np.inf
    assert np.isnan(xi[2])
    assert xi[3] == pytest.approx(0.5671432904097838, rel=1e-15)  # omega constant
    assert xi[4] == 0.0
    assert thermal.solve_consistency(0.0) == 0.0
    assert thermal.solve_consistency(np.inf) == np.inf
    assert math.isnan(thermal.solve_consistency(np.nan))


def test_tiny_phi_gives_phi():
    # W(phi) = phi - phi**2 + ..., so phi itself to rounding below 1e-17
    phi = np.array([5e-324, 1e-310, 1e-300, 1e-200, 1e-20])
    assert np.array_equal(thermal.solve_consistency(phi), phi)


def test_monotone_in_phi():
    phi = np.concatenate([[0.0], np.logspace(-300, 300, 300_001)])
    xi = thermal.solve_consistency(phi)
    assert np.all(np.diff(xi) >= 0)
    assert np.all(xi[1:] > 0)


@pytest.mark.parametrize("shape", [(), (1,), (7,), (3, 4), (2, 3, 5), (0,), (4, 0)])
def test_any_shape(shape):
    rng = np.random.default_rng(1)
    phi = 10.0 ** rng.uniform(-5, 5, size=shape)
    xi = thermal.solve_consistency(phi)
    if shape == ():
        assert isinstance(xi, float)
    else:
        assert isinstance(xi, np.ndarray) and xi.shape == shape
    np.testing.assert_allclose(xi, lambertw(phi).real, rtol=RTOL_SOLVER, atol=0)


def test_non_contiguous_and_list_input():
    phi = np.logspace(-3, 3, 24).reshape(4, 6)
    for view in (phi.T, phi[:, ::2], np.asfortranarray(phi)):
        xi = thermal.solve_consistency(view)
        assert xi.shape == view.shape
        np.testing.assert_array_equal(xi, thermal.solve_consistency(np.ascontiguousarray(view)))
        np.testing.assert_allclose(xi, lambertw(view).real, rtol=RTOL_SOLVER)
    assert thermal.solve_consistency([1, 2, 3]) == pytest.approx(lambertw([1, 2, 3]).real)
    assert isinstance(thermal.solve_consistency(2), float)


@pytest.mark.parametrize("bad", [-1.0, -1e-300, -np.inf, [1.0, -2.0], [[0.0], [-0.5]], 1j,
                                 [1.0 + 0j], "3", None])
def test_bad_phi_raises_naming_phi(bad):
    with pytest.raises(ValueError, match="phi"):
        thermal.solve_consistency(bad)


def test_kernel_status_for_negative_phi():
    # Python rejects phi < 0; the kernel itself flags it and returns NaN.
    xi, status = thermal_solve(n=3, phi=np.array([1.0, -1.0, 2.0]))
    assert status == 2
    assert np.isnan(xi[1]) and xi[0] == pytest.approx(0.5671432904097838)
    xi, status = thermal_solve(n=2, phi=np.array([1.0, 2.0]))
    assert status == 0


# --------------------------------------------------------------------------
# Fig 5 approximations
# --------------------------------------------------------------------------

@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_small_phi_series_has_its_order(order):
    phi = np.array([1e-3, 3e-3, 1e-2])
    err = np.abs(thermal.xi_series_small(phi, order) - thermal.solve_consistency(phi))
    # first omitted term: (-(n))**(n-1)/n! phi**n with n = order + 1
    n = order + 1
    first_omitted = n ** (n - 1) / math.factorial(n) * phi**n
    np.testing.assert_allclose(err, first_omitted, rtol=0.1)


def test_small_phi_series_default_is_phi_minus_phi_squared():
    assert thermal.xi_series_small(0.01) == pytest.approx(0.01 - 1e-4, rel=1e-15)
    assert thermal.xi_series_small(0.01, order=1) == 0.01


def test_large_phi_asymptotics():
    phi = np.logspace(3, 300, 50)
    xi = thermal.solve_consistency(phi)
    one = thermal.xi_asymptotic_log(phi)
    two = thermal.xi_asymptotic_loglog(phi)
    np.testing.assert_allclose(one, np.log(phi), rtol=1e-15)
    assert np.all(one > xi)  # ln(phi) is an upper bound for phi > e
    e1, e2 = np.abs(one / xi - 1), np.abs(two / xi - 1)
    assert np.all(e2 < e1)
    assert np.all(np.diff(e1) < 0) and np.all(np.diff(e2) < 0)  # asymptotic
    assert e2[-1] < 1e-4


def test_approximation_arguments():
    with pytest.raises(ValueError, match="phi"):
        thermal.xi_series_small(-0.1)
    with pytest.raises(ValueError, match="order"):
        thermal.xi_series_small(0.1, order=0)
    with pytest.raises(ValueError, match="phi"):
        thermal.xi_asymptotic_log(0.0)
    with pytest.raises(ValueError, match="phi"):
        thermal.xi_asymptotic_loglog(1.0)


# --------------------------------------------------------------------------
# Heated cone (section 3.1)
# --------------------------------------------------------------------------

def test_isothermal_cone_eq46():
    v = np.array([0.0, 0.5, 1.0, 2.0, np.inf])
    expected = [0.0, (2.0 - 0.25) / 2.25, 1.0, 1.0, 1.0]
    np.testing.assert_allclose(thermal.mu_over_c_isothermal(v), expected, rtol=1e-15)
    vc = np.linspace(0, 1, 1001)
    assert np.all(np.diff(thermal.mu_over_c_isothermal(vc)) > 0)


def test_heated_equals_isothermal_without_heating():
    vc = np.logspace(-3, 3, 601)
    assert np.array_equal(thermal.mu_over_c_heated(0.0, vc), thermal.mu_over_c_isothermal(vc))
    np.testing.assert_allclose(
        thermal.mu_over_c_heated(1e-12, vc[vc < 10]),
        thermal.mu_over_c_isothermal(vc[vc < 10]), rtol=1e-9)
    # and heating really lowers it where vt < 1
    assert thermal.mu_over_c_heated(0.1, 0.9) < thermal.mu_over_c_isothermal(0.9)


def test_heated_cone_model_md_value():
    # docs/model.md section 4: eq 52 gives 0.8386 at chi = 1, vc = 1
    assert thermal.mu_over_c_heated(1.0, 1.0) == pytest.approx(0.8386, abs=5e-5)


@pytest.mark.parametrize("chi", [0.01, 0.1, 1 / math.e, 1.0, 10.0])
def test_vt_maximum_at_extremal_velocity(chi):
    vc = np.logspace(-2, 4, 2_000_001)
    v = thermal.vt(chi, vc)
    i = np.argmax(v)
    assert v[i] == pytest.approx(1 / math.sqrt(math.e * chi), rel=1e-10)
    assert vc[i] == pytest.approx(thermal.extremal_velocity(chi), rel=1e-4)
    assert thermal.extremal_velocity(chi) == pytest.approx(math.sqrt(math.e / chi), rel=1e-15)
    # xi* = 1 there, and vt at vc_E is the maximum to rounding
    assert thermal.xi_star(chi, thermal.extremal_velocity(chi)) == pytest.approx(1.0, rel=1e-14)
    assert thermal.vt(chi, thermal.extremal_velocity(chi)) >= v[i] * (1 - 1e-15)


def test_critical_chi():
    assert thermal.CHI_CRITICAL == pytest.approx(0.36787944117144233, rel=1e-15)
    vc = np.logspace(-2, 4, 200_001)
    for chi in (0.01, 0.1, 0.3, 0.36):
        assert np.max(thermal.mu_over_c_heated(chi, vc)) == 1.0, chi
    for chi in (0.375, 0.5, 1.0, 10.0):
        assert np.max(thermal.mu_over_c_heated(chi, vc)) < 1.0, chi
    # at chi_c exactly the maximum vt is 1 (to rounding)
    assert thermal.vt(thermal.CHI_CRITICAL, math.e) == pytest.approx(1.0, rel=1e-14)


@pytest.mark.parametrize("chi", [0.01, 0.3, 1.0, 5.0])
def test_eq54_agrees_with_eq52(chi):
    alpha = math.log(2) / 30
    vc = np.logspace(-2, 3, 501)
    dT = thermal.xi_star(chi, vc) / alpha
    via_temperature = thermal.mu_over_c_temperature(dT, alpha, alpha / chi)
    np.testing.assert_allclose(via_temperature, thermal.mu_over_c_heated(chi, vc),
                               rtol=1e-12, atol=1e-15)
    # and through the material functions: beta = alpha / chi_cone
    d = 2e-6
    chi_m = thermal.chi_rough(alpha=alpha, rms_height=d, **PAPER)
    b = thermal.beta(indentation=d, **PAPER)
    assert b == pytest.approx(alpha / chi_m, rel=1e-14)


def test_cone_broadcasting():
    chi = np.array([[0.1], [1.0]])
    vc = np.array([0.5, 1.0, 2.0])
    out = thermal.mu_over_c_heated(chi, vc)
    assert out.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            assert out[i, j] == thermal.mu_over_c_heated(float(chi[i, 0]), float(vc[j]))
    assert isinstance(thermal.vt(0.1, 1.0), float)
    assert thermal.xi_star(0.5, [1.0, 2.0]).shape == (2,)


@pytest.mark.parametrize("func,kwargs,name", [
    (thermal.xi_star, dict(chi=-0.1, vc=1.0), "chi"),
    (thermal.xi_star, dict(chi=0.1, vc=-1.0), "vc"),
    (thermal.vt, dict(chi=np.nan, vc=1.0), "chi"),
    (thermal.vt, dict(chi=0.1, vc=np.inf), "vc"),
    (thermal.mu_over_c_isothermal, dict(vc=-0.5), "vc"),
    (thermal.mu_over_c_heated, dict(chi=0.1, vc=[1.0, -1.0]), "vc"),
    (thermal.mu_over_c_temperature, dict(dT=-1.0, alpha=0.02, beta=1.0), "dT"),
    (thermal.mu_over_c_temperature, dict(dT=1.0, alpha=-0.02, beta=1.0), "alpha"),
    (thermal.mu_over_c_temperature, dict(dT=1.0, alpha=0.02, beta="x"), "beta"),
    (thermal.extremal_velocity, dict(chi=0.0), "chi"),
    (thermal.alpha_from_halving, dict(dT_half=0.0), "dT_half"),
    (thermal.alpha_from_activation, dict(U0=-1e-20, T0=300.0), "U0"),
    (thermal.alpha_from_activation, dict(U0=1e-20, T0=0.0), "T0"),
    (thermal.thermal_length, dict(conductivity=0.0, viscosity=1.0, shear_modulus=1.0, alpha=1.0), "conductivity"),
    (thermal.thermal_length, dict(conductivity=1.0, viscosity=-1.0, shear_modulus=1.0, alpha=1.0), "viscosity"),
    (thermal.chi_rough, dict(conductivity=1.0, viscosity=1.0, shear_modulus=0.0, alpha=1.0, rms_height=1.0), "shear_modulus"),
    (thermal.chi_rough, dict(conductivity=1.0, viscosity=1.0, shear_modulus=1.0, alpha=1.0, rms_height=-1.0), "rms_height"),
    (thermal.beta, dict(conductivity=1.0, viscosity=1.0, shear_modulus=1.0, indentation=0.0), "indentation"),
])
def test_bad_arguments_raise_naming_them(func, kwargs, name):
    with pytest.raises(ValueError, match=f"^{name} "):
        func(**kwargs)


# --------------------------------------------------------------------------
# Material groups (section 2.5, eqs 65-66)
# --------------------------------------------------------------------------

def test_alpha():
    assert thermal.alpha_from_halving() == pytest.approx(0.0231, abs=5e-5)
    assert thermal.alpha_from_halving(30.0) == math.log(2) / 30
    assert thermal.alpha_from_halving(np.inf) == 0.0
    # "30 K halves eta at 300 K": U0 = 10 ln 2 kB T0 (docs/model.md section 5)
    T0 = 300.0
    U0 = 10 * math.log(2) * KB * T0
    assert thermal.alpha_from_activation(U0, T0) == pytest.approx(
        thermal.alpha_from_halving(30.0), rel=1e-14)
    np.testing.assert_allclose(
        thermal.alpha_from_activation(U0, np.array([150.0, 300.0])),
        [4 * math.log(2) / 30, math.log(2) / 30], rtol=1e-14)


def test_paper_chi_and_thermal_length():
    alpha = thermal.alpha_from_halving(30.0)
    chi = thermal.chi_rough(alpha=alpha, rms_height=H, **PAPER)
    lt = thermal.thermal_length(alpha=alpha, **PAPER)
    assert chi == pytest.approx(0.00889, abs=5e-6)
    assert lt / H == pytest.approx(10.6, abs=0.05)
    assert chi == pytest.approx((H / lt) ** 2, rel=1e-14)
    b = thermal.beta(indentation=H, **PAPER)
    assert b == pytest.approx(alpha / chi, rel=1e-14)


def test_no_heating_limits():
    assert thermal.thermal_length(alpha=0.0, **PAPER) == np.inf
    assert thermal.chi_rough(alpha=0.0, rms_height=H, **PAPER) == 0.0
    assert thermal.chi_rough(conductivity=np.inf, viscosity=1e4, shear_modulus=1e7,
                             alpha=0.02, rms_height=H) == 0.0


def test_written_out_constants_are_scipys():
    """k and R are literals (scipy.constants is slow to import); they must be
    the same doubles as scipy's CODATA values."""
    import scipy.constants

    from pyfric import shift, thermal

    assert thermal._BOLTZMANN == scipy.constants.k
    assert shift._GAS_CONSTANT == scipy.constants.R
