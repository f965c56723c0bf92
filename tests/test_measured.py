"""Measured topographies and their 1-D substitute (issue 11, docs/model.md section 7).

SurfaceTopography reads, detrends and transforms; these tests check its
normalisation against Parseval, the MDR substitute against the moments of
synthetic isotropic 2-D surfaces, the line-scan route against the
closed-form factor, and that the real files in tests/data give friction.
"""

import os
import sys

import numpy as np
import pytest
from scipy import special

st = pytest.importorskip("SurfaceTopography")
from SurfaceTopography.Generation import fourier_synthesis  # noqa: E402

from pyfric import Material, contact, surface  # noqa: E402
from reference_spectra import line_scan_spectrum, two_sided_sum  # noqa: E402

DATA = os.path.join(os.path.dirname(__file__), "data")
SUR = os.path.join(DATA, "sur-2.sur")
OPDX = os.path.join(DATA, "opdx-3.opdx")
RUBBER = Material(shear_modulus=10e6, viscosity=1e4)


def _ones(n):
    return np.ones(n)  # random phases only: every mode carries exactly C(q)


def _map(n=256, length=1e-3, hurst=0.8, seed=3, **kwargs):
    args = dict(hurst=hurst, rms_height=1e-6, short_cutoff=8 * length / n,
                long_cutoff=length / 4, rolloff=1.0, amplitude_distribution=_ones)
    args.update(kwargs)
    return fourier_synthesis((n, n), (length, length), unit="m", rng=seed, **args)


def _spectral_moments_2d(h, length):
    """<h^2> and <|grad h|^2> of a periodic map, from its FFT (numpy only)."""
    n = h.shape[0]
    f = np.fft.fft2(h - h.mean()) / h.size
    k = np.fft.fftfreq(n, 1.0 / n) * 2 * np.pi / length
    q2 = k[:, None] ** 2 + k[None, :] ** 2
    power = np.abs(f) ** 2
    return power.sum(), (q2 * power).sum()


# --------------------------------------------------------------------------
# SurfaceTopography's normalisation (what the conversions rely on)
# --------------------------------------------------------------------------

def test_surface_topography_spectra_obey_parseval_with_2pi():
    rng = np.random.default_rng(4)
    h = rng.normal(size=(64, 48))
    h -= h.mean()  # the q = 0 term carries the mean
    sx, sy = 2e-4, 1.5e-4
    t = st.Topography(h, (sx, sy), periodic=True, unit="m")
    _, _, c = t.power_spectrum_from_area(window="None", return_map=True, reliable=False)
    total = np.sum(c) * (2 * np.pi / sx) * (2 * np.pi / sy) / (2 * np.pi) ** 2
    assert total == pytest.approx(h.var(), rel=1e-12)
    line = st.UniformLineScan(h[:, 0], (sx,), periodic=True, unit="m")
    q, c1 = line.power_spectrum_from_profile(window="None", resampling_method=None, reliable=False)
    # one-sided k = 0 .. n/2 - 1 (no Nyquist): add the Nyquist term by hand
    nyquist = np.abs(np.fft.fft(h[:, 0])[32]) ** 2 / 64**2
    total = (2 * np.sum(c1[1:]) * 2 * np.pi / sx / (2 * np.pi)) + nyquist
    assert total == pytest.approx(h[:, 0].var(), rel=1e-12)


# --------------------------------------------------------------------------
# 2-D maps: MDR keeps <h^2> and <|grad h|^2>
# --------------------------------------------------------------------------

@pytest.mark.parametrize("hurst", [0.3, 0.8])
@pytest.mark.parametrize("amplitudes", ["phase only", "gaussian"])
def test_mdr_keeps_moments_of_isotropic_surface(hurst, amplitudes):
    length = 1e-3
    kwargs = {} if amplitudes == "phase only" else dict(amplitude_distribution=None)
    t = _map(length=length, hurst=hurst, **kwargs)
    h2, g2 = _spectral_moments_2d(t.heights(), length)
    res = surface.substitute(t, realizations=3, seed=5)
    assert res.profiles.shape == (3, 256) and res.periodic and res.kind == "mdr"
    assert res.source.window == "none"  # periodic map: no window
    # every 2-D mode is inside the disc the shells cover: <h^2> exactly
    np.testing.assert_allclose(np.mean(res.profiles**2, axis=1), h2, rtol=1e-10)
    assert res.rms_height == pytest.approx(np.sqrt(h2), rel=1e-10)
    # the gradient: shell centres stand for |q| within dq/2
    assert res.rms_slope_continuum**2 == pytest.approx(g2, rel=0.03)
    # the substitute's own spectral slope, measured on its profiles
    q, c = surface.power_spectrum(res.profiles, res.dx)
    g2_1d = two_sided_sum(q * q * c, 256) * 2 * np.pi / length
    np.testing.assert_allclose(g2_1d, res.rms_slope_continuum**2, rtol=1e-9)
    # the eq 14 slope of the profiles
    np.testing.assert_allclose(surface.rms_slope(res.profiles, res.dx), res.rms_slope, rtol=1e-10)


def test_mdr_spectrum_is_pi_q_c2d():
    # away from the shells of few modes, C1D = pi q C2D of the prescribed spectrum
    n, length, hurst = 256, 1e-3, 0.8
    t = _map(n=n, length=length, hurst=hurst, long_cutoff=None, short_cutoff=None)
    h = t.heights()
    f = np.fft.fft2(h) / h.size
    k = np.fft.fftfreq(n, 1.0 / n) * 2 * np.pi / length
    qq = np.hypot(k[:, None], k[None, :])
    dq = 2 * np.pi / length
    modes = (qq > 0) & (qq < np.pi * n / length)
    # C2D (eq 1) of phase-only modes is exactly c q^-(2+2H): find c
    c2d_prefactor = np.median((np.abs(f) ** 2 / dq**2 * qq ** (2 + 2 * hurst))[modes])
    res = surface.substitute(t, seed=1)
    q, c1d = res.spectrum
    band = (q > 10 * dq) & (q < 0.8 * np.pi * n / length)
    expected = np.pi * q * c2d_prefactor * q ** (-2 - 2 * hurst)
    # shell by shell within the lattice's fluctuation of modes per shell
    # (the Gauss circle problem), and on average
    np.testing.assert_allclose(c1d[band], expected[band], rtol=0.15)
    assert np.mean(c1d[band] / expected[band]) == pytest.approx(1.0, abs=0.02)


def test_substitute_profiles_are_from_spectrum_of_its_spectrum():
    t = _map(n=128)
    for n, length in [(None, None), (300, 2e-3)]:
        res = surface.substitute(t, n=n, length=length, realizations=2, seed=9)
        again = surface.from_spectrum(res.spectrum, res.profiles.shape[1], res.length,
                                      realizations=2, seed=9)
        assert np.array_equal(again, res.profiles)
    assert res.length == 2e-3 and res.dx == pytest.approx(2e-3 / 300)
    # beyond the measured size (L > 1 mm) there is no measured power
    q, c = res.spectrum
    assert np.all(c[q < 2 * np.pi / 1e-3 * 0.99] == 0)
    assert not res.profiles.flags.writeable


# --------------------------------------------------------------------------
# Line scans: the closed-form factor
# --------------------------------------------------------------------------

@pytest.mark.parametrize("hurst", [0.5, 0.8])
def test_line_scan_factor_on_synthetic_line_scans(hurst):
    # rows of a synthetic isotropic map, against pi q C2D of that map
    n, length = 512, 1e-3
    t = _map(n=n, length=length, hurst=hurst, long_cutoff=None, short_cutoff=None, seed=11)
    h = t.heights()
    dq = 2 * np.pi / length
    k = np.fft.fftfreq(n, 1.0 / n) * dq
    qq = np.hypot(k[:, None], k[None, :])
    modes = (qq > 0) & (qq < np.pi * n / length)
    f = np.fft.fft2(h) / h.size
    c2d_prefactor = np.median((np.abs(f) ** 2 / dq**2 * qq ** (2 + 2 * hurst))[modes])
    q, c_line = surface.power_spectrum(h.T, length / n)  # each row a scan along x
    c_line = c_line.mean(axis=0)
    band = (q > 8 * dq) & (q < np.pi * n / length / 8)
    ratio = np.pi * q * c2d_prefactor * q ** (-2 - 2 * hurst) / c_line
    expected = np.sqrt(np.pi) * special.gamma(1 + hurst) / special.gamma(0.5 + hurst)
    assert np.exp(np.mean(np.log(ratio[band]))) == pytest.approx(expected, rel=0.04)


def test_substitute_of_a_line_scan_is_the_mdr_substitute():
    # a line scan whose spectrum is exactly the line integral of a known
    # isotropic C2D (random phases, through from_spectrum): the substitute
    # must give back pi q C2D in the power-law range, and both moments
    hurst, n, length = 0.7, 4096, 1e-3
    dq = 2 * np.pi / length
    q_top = np.pi * n / length
    c2d = lambda q: (q / dq) ** (-2.0 - 2.0 * hurst) * 1e-24
    q = dq * np.arange(1, n // 2 + 1)
    sample = np.geomspace(q[0], q[-1], 60)
    c_line = (sample, line_scan_spectrum(c2d, sample))
    z = surface.from_spectrum(c_line, n, length, seed=2)[0]
    scan = st.UniformLineScan(z, (length,), periodic=True, unit="m")
    res = surface.substitute(scan, realizations=2, seed=3)
    assert res.fit is not None and res.fit.hurst == pytest.approx(hurst, abs=0.03)
    q_res, c_res = res.spectrum
    band = (q_res > 10 * dq) & (q_res < q_top / 10)
    np.testing.assert_allclose(c_res[band], np.pi * q_res[band] * c2d(q_res[band]), rtol=0.15)
    # the MDR moments of the 2-D spectrum over the same band of wave numbers
    h2 = two_sided_sum(np.pi * q * c2d(q), n) * dq
    g2 = two_sided_sum(np.pi * q**3 * c2d(q), n) * dq
    assert res.rms_height**2 == pytest.approx(h2, rel=0.1)
    assert res.rms_slope_continuum**2 == pytest.approx(g2, rel=0.1)


# --------------------------------------------------------------------------
# The real files
# --------------------------------------------------------------------------

@pytest.mark.parametrize("path,dim,points", [(SUR, 2, (563, 484)), (OPDX, 1, (3001,))])
@pytest.mark.parametrize("kind", ["mdr", "profile"])
def test_real_files_give_finite_friction(path, dim, points, kind):
    seed = 4 if kind == "mdr" else None
    res = surface.substitute(path, kind=kind, realizations=2 if kind == "mdr" else 1, seed=seed)
    src = res.source
    assert (src.file, src.dim, src.nb_grid_pts, src.kind) == (path, dim, points, kind)
    assert src.format.split()[0] == os.path.splitext(path)[1][1:]
    assert src.window == "hann"  # measurements are not periodic
    assert res.periodic == (kind == "mdr")
    assert np.all(np.isfinite(res.profiles)) and res.rms_height > 0 and res.rms_slope > 0
    assert res.profiles.shape[1] == points[0]
    attrs = src.as_attrs()
    assert attrs["surface_file"] == path and all(isinstance(v, (str, int, float)) for v in attrs.values())
    # friction on the substitute: finite, positive, in contact
    d = [0.0, res.rms_height]
    v = [1e-4, 1e-2]
    ss = contact.steady_state(res.profiles[0], res.dx, d, v, RUBBER, periodic=res.periodic)
    assert np.all(np.isfinite(ss.mu)) and np.all(ss.mu > 0)
    assert np.all(ss.normal_force > 0)


def test_sur_file_provenance():
    res = surface.substitute(SUR, seed=1)
    raw = st.open_topography(SUR).topography()
    assert res.source.undefined_points == np.ma.count_masked(raw.heights()) > 0
    # the measured RMS height and gradient, against SurfaceTopography's
    t = raw.to_unit("m").interpolate_undefined_data().detrend("height")
    assert res.source.measured_rms_height == pytest.approx(t.Sq(), rel=1e-12)
    assert res.source.measured_rms_slope == pytest.approx(t.rms_gradient(), rel=0.01)
    assert res.source.detrend == "height" and res.source.physical_sizes == pytest.approx(
        [s * 1e-3 for s in raw.physical_sizes], rel=1e-12)  # mm in the file


def test_no_window_keeps_the_maps_height_exactly():
    # window="none" on the (non-periodic) real map: the substitute carries
    # the power of every mode within |q| < pi/dx of the detrended map, by
    # Parseval against numpy's FFT of the same heights; the default Hann
    # window keeps less (its radial window ignores the corners)
    t = st.open_topography(SUR).topography().to_unit("m").interpolate_undefined_data()
    h = np.asarray(t.detrend("height").heights())
    (nx, ny), (sx, sy) = h.shape, t.physical_sizes
    f = np.fft.fft2(h - h.mean()) / h.size
    kx = np.fft.fftfreq(nx, 1.0 / nx) * 2 * np.pi / sx
    ky = np.fft.fftfreq(ny, 1.0 / ny) * 2 * np.pi / sy
    qq = np.hypot(kx[:, None], ky[None, :])
    dq = 2 * np.pi / sx
    shells = int(np.floor(np.pi * min(nx / sx, ny / sy) / dq - 0.5))
    inside = (qq > 0) & (np.rint(qq / dq) <= shells)
    plain = surface.substitute(SUR, seed=1, window="none")
    assert plain.source.window == "none"
    assert plain.rms_height**2 == pytest.approx(np.sum(np.abs(f[inside]) ** 2), rel=1e-10)
    assert plain.rms_height == pytest.approx(h.std(), rel=0.01)
    hann = surface.substitute(SUR, seed=1)
    assert hann.source.window == "hann" and hann.rms_height < 0.6 * plain.rms_height
    traces = surface.substitute(SUR, kind="profile", window="none")
    q, c = surface.power_spectrum(traces.profiles, traces.dx)
    np.testing.assert_array_equal(traces.spectrum[1], c.mean(axis=0))
    with pytest.raises(ValueError, match="window"):
        surface.substitute(SUR, window="kaiser")


def test_profile_kind_is_the_detrended_trace():
    res = surface.substitute(OPDX, kind="profile")
    t = st.open_topography(OPDX).topography().to_unit("m").detrend("height")
    z = t.heights() - t.heights().mean()
    np.testing.assert_allclose(res.profiles[0], z, rtol=0, atol=1e-15)
    assert res.dx == pytest.approx(t.physical_sizes[0] / 3001, rel=1e-12)
    # eq 14 without wrapping round (the trace has ends)
    assert res.rms_slope == pytest.approx(np.sqrt(np.mean((np.diff(z) / res.dx) ** 2)), rel=1e-12)
    # resampled to 1000 sites over the first 20 um: linear interpolation
    short = surface.substitute(OPDX, kind="profile", n=1000, length=20e-6)
    x = np.arange(1000) * 20e-9
    expected = np.interp(x, np.arange(3001) * t.physical_sizes[0] / 3001, t.heights())
    np.testing.assert_allclose(short.profiles[0], expected - expected.mean(), atol=1e-15)
    # a map: lines along x (columns of SurfaceTopography's (nx, ny)
    # heights), the middle one alone, evenly spread along y for several
    m = st.open_topography(SUR).topography().to_unit("m").interpolate_undefined_data().detrend("height")
    heights = np.asarray(m.heights())
    lines = heights - heights.mean(axis=0)
    one = surface.substitute(SUR, kind="profile")
    np.testing.assert_allclose(one.profiles[0], lines[:, 484 // 2], rtol=0, atol=1e-18)
    rows = surface.substitute(SUR, kind="profile", realizations=4)
    assert rows.profiles.shape == (4, 563)
    distance = np.abs(rows.profiles[:, :, None] - lines[None, :, :]).max(axis=1)
    cols = [int(np.flatnonzero(distance[r] < 1e-18)[0]) for r in range(4)]
    assert cols == sorted(set(cols)) and cols[-1] - cols[0] > 484 // 2


def test_profile_kind_periodic_trace():
    # a periodic scan: used as it is (mean removed), no window, eq 14 with
    # wrap-around; its spectral slope from the full FFT (numpy), Nyquist included
    rng = np.random.default_rng(8)
    n, length = 512, 1e-4
    z = rng.normal(size=n) * 1e-8
    res = surface.substitute(st.UniformLineScan(z, (length,), periodic=True, unit="m"), kind="profile")
    assert res.periodic and res.source.window == "none" and res.source.detrend == "center"
    np.testing.assert_allclose(res.profiles[0], z - z.mean(), rtol=0, atol=1e-22)
    assert res.rms_slope == pytest.approx(surface.rms_slope(z, length / n), rel=1e-12)
    f = np.fft.fft(z) / n
    k = np.fft.fftfreq(n, 1.0 / n) * 2 * np.pi / length
    assert res.rms_slope_continuum**2 == pytest.approx(np.sum(k * k * np.abs(f) ** 2), rel=1e-10)


# --------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------

def test_missing_file_names_it(tmp_path):
    path = str(tmp_path / "nowhere.sur")
    with pytest.raises(FileNotFoundError, match="nowhere.sur"):
        surface.substitute(path)


@pytest.mark.parametrize("content", [b"garbage, not a topography\n", "truncated"])
def test_corrupt_file_names_it(tmp_path, content):
    path = tmp_path / "broken.sur"
    if content == "truncated":
        content = open(SUR, "rb").read()[:5000]
    path.write_bytes(content)
    with pytest.raises(ValueError, match="broken.sur"):
        surface.substitute(path)


def test_missing_surface_topography_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "SurfaceTopography", None)  # import fails
    with pytest.raises(ImportError, match=r"pyfric\[topography\]"):
        surface.substitute(SUR)


BAD = [
    (dict(kind="raw"), "kind"),
    (dict(detrend="plane"), "detrend"),
    (dict(n=3), "n"),
    (dict(n=100.5), "n"),
    (dict(length=-1e-3), "length"),
    (dict(realizations=0), "realizations"),
    (dict(seed=-1), "seed"),
    (dict(kind="profile", seed=1), "seed"),
    (dict(kind="profile", realizations=2, topography=OPDX), "realizations"),
    (dict(kind="profile", realizations=500), "realizations"),
    (dict(kind="profile", length=1.0), "length"),
    (dict(topography=42), "topography"),
]


@pytest.mark.parametrize("change,name", BAD)
def test_bad_input_names_argument(change, name):
    args = dict(topography=SUR)
    args.update(change)
    with pytest.raises(ValueError, match=name):
        surface.substitute(args.pop("topography"), **args)


def test_topography_without_unit():
    t = fourier_synthesis((32, 32), (1.0, 1.0), hurst=0.5, rms_height=1.0, rng=1)
    with pytest.raises(ValueError, match="unit"):
        surface.substitute(t)
