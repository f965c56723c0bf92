"""pyfric.sweep(surface=...) and the [surface] table (issue 11, docs/model.md section 7).

A measured topography (MDR substitute or its traces) and a spectrum given by
parameters, swept like the Hurst exponents: realization by realization the
sweep is the direct steady state on the profiles pyfric.surface.substitute /
from_spectrum give, bit-identical whatever the executor, chunk size or
worker count, resumable from checkpoints whose hash follows the file's
contents and not its path; the TOML table and the command line give the
same Dataset.
"""

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from functools import partial

import numpy as np
import pytest
import xarray as xr

pytest.importorskip("SurfaceTopography")

import pyfric  # noqa: E402
from pyfric import cli, contact, surface, sweeps  # noqa: E402

DATA = os.path.join(os.path.dirname(__file__), "data")
SUR = os.path.join(DATA, "sur-2.sur")
OPDX = os.path.join(DATA, "opdx-3.opdx")
MAT = pyfric.Material(shear_modulus=10e6, viscosity=1e4)
GRID = dict(dbar=[0.2, 1.0], v_h=[0.1, 3.0, 100.0], material=MAT, progress=False)
N = 128          # sites: the file resampled (MDR: fewer modes; traces: interpolated)
R = 5            # realizations
SPECTRUM = {"hurst": 0.6, "rms_height": 2e-7, "q_r": 3e3, "q_f": 2e4, "n": N, "length": 0.01}


def _surfaces():
    """The three kinds of surface source, by name -> the sweep's surface= keyword."""
    return {
        "file-mdr": {"file": SUR, "n": N},
        "file-profile": {"file": SUR, "kind": "profile", "n": N},
        "spectrum": dict(SPECTRUM),
    }


@pytest.fixture(scope="module")
def references():
    """Each kind swept in-process, one chunk: the reference for the others."""
    return {name: sweeps.sweep(surface=s, realizations=R, seed=3, workers=1, **GRID)
            for name, s in _surfaces().items()}


def _assert_bit_identical(a, b):
    assert a.identical(b)
    for name in a.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


# --------------------------------------------------------------------------
# What the sweep computes: the direct steady states on the right profiles
# --------------------------------------------------------------------------

def _direct_profiles(name):
    """(profiles, dx, periodic) from the public functions, not through the sweep."""
    if name == "file-mdr":
        sub = surface.substitute(SUR, n=N, realizations=R, seed=3)
        return sub.profiles, sub.dx, True
    if name == "file-profile":
        sub = surface.substitute(SUR, n=N, kind="profile", realizations=R)
        return sub.profiles, sub.dx, False
    s = SPECTRUM
    q_i = 2 * np.pi / s["length"]
    bound = partial(surface.self_affine_spectrum, hurst=s["hurst"], q_i=q_i, q_f=s["q_f"],
                    q_r=s["q_r"])
    z = surface.from_spectrum(bound, N, s["length"], realizations=R, seed=3,
                              rms_height=s["rms_height"])
    return z, s["length"] / N, True


@pytest.mark.parametrize("name", ["file-mdr", "file-profile", "spectrum"])
def test_sweep_is_the_direct_steady_state_on_the_profiles(references, name):
    ds = references[name]
    z, dx, periodic = _direct_profiles(name)
    assert ds.mu.dims == ("surface", "realization", "dbar", "v_h")
    # h and gradz measured on the profiles themselves (numpy): the MDR and
    # spectrum values hold for every realization (random phases only)
    steps = np.diff(z, axis=1, append=z[:, :1]) if periodic else np.diff(z, axis=1)
    if name == "file-profile":
        h = np.sqrt(np.mean(z**2))
        gradz = np.sqrt(np.mean(steps**2)) / dx
    else:
        h = np.sqrt(np.mean(z**2, axis=1))
        gradz = np.sqrt(np.mean(steps**2, axis=1)) / dx
        assert np.ptp(h) < 1e-12 * h[0] and np.ptp(gradz) < 1e-12 * gradz[0]
        h, gradz = h[0], gradz[0]
    assert ds.attrs["rms_height"] == pytest.approx(h, rel=1e-12)
    assert float(ds.gradz[0]) == pytest.approx(gradz, rel=1e-12)
    assert ds.attrs["n"] == N and ds.attrs["dx"] == dx
    h_sweep, g_sweep = ds.attrs["rms_height"], float(ds.gradz[0])
    for r in range(R):
        res = contact.steady_state_dimensionless(
            z[r], dx, GRID["dbar"], GRID["v_h"], MAT, rms_height=h_sweep, rms_slope=g_sweep,
            periodic=periodic)
        np.testing.assert_array_equal(ds.mu.values[0, r], res.mu)
        np.testing.assert_array_equal(ds.F_N.values[0, r], res.normal_force)
        np.testing.assert_array_equal(ds.d.values, res.indentation)
        np.testing.assert_array_equal(ds.v0.values[0], res.velocity)
    assert np.all(np.isfinite(ds.mu_mean)) and np.all(ds.mu_mean > 0)


def test_source_gives_substitute_profiles_bit_for_bit_in_any_chunk():
    sub = surface.substitute(SUR, n=N, realizations=7, seed=9)
    source, count = sweeps._surface_args.make_surface(surface=sub, realizations=7)
    assert count == 7
    for r0, r1 in [(0, 7), (0, 1), (2, 5), (6, 7)]:
        np.testing.assert_array_equal(source.profiles(0, 9, r0, r1), sub.profiles[r0:r1])
    assert source.rms_height == sub.rms_height and source.gradz == sub.rms_slope


def test_default_spectrum_is_the_papers_self_affine_surface():
    """{"hurst": H} with default cut-offs and no roll-off is eq 2 on the grid:
    the profiles of sweep(hurst=H), to rounding, and its exact gradz."""
    n, length, h, hurst = 256, 0.01, 0.5e-6, 0.7
    source, _ = sweeps._surface_args.make_surface(surface={"hurst": hurst, "n": n})
    expected = surface.self_affine(n, length, h, hurst, realizations=4, seed=5)
    np.testing.assert_allclose(source.profiles(0, 5, 0, 4), expected, rtol=0, atol=1e-12 * h)
    assert source.gradz == pytest.approx(surface.rms_slope_exact(n, length, h, hurst),
                                         rel=1e-12)
    a = sweeps.sweep(surface={"hurst": hurst, "n": n}, realizations=4, seed=5, workers=1,
                     **GRID)
    b = sweeps.sweep(hurst=hurst, n=n, realizations=4, seed=5, workers=1, **GRID)
    np.testing.assert_allclose(a.mu.values[0], b.mu.values[0], rtol=1e-9)


def test_line_scan_traces_and_defaults():
    # a line scan has one trace: the default realizations is 1 there
    ds = sweeps.sweep(surface={"file": OPDX, "kind": "profile", "n": 256}, workers=1, **GRID)
    assert ds.sizes["realization"] == 1 and ds.attrs["surface_dim"] == 1
    # a Substitute's traces: all of them by default, the first R if asked
    # (on SI axes: dbar and vH refer to the h and gradz of the traces used)
    sub = surface.substitute(SUR, n=N, kind="profile", realizations=6)
    si = dict(indentation=[0.0, 5e-9], velocity=[1e-3, 0.1], material=MAT, progress=False)
    every = sweeps.sweep(surface=sub, workers=1, **si)
    first = sweeps.sweep(surface=sub, realizations=2, workers=1, **si)
    assert every.sizes["realization"] == 6
    np.testing.assert_array_equal(first.mu.values, every.mu.values[:, :2])
    assert every.attrs["surface_periodic"] == 0
    assert every.attrs["rms_height"] == sub.rms_height
    assert first.attrs["rms_height"] == pytest.approx(np.sqrt(np.mean(sub.profiles[:2] ** 2)),
                                                      rel=1e-14)


# --------------------------------------------------------------------------
# Labels, attrs, provenance, netCDF
# --------------------------------------------------------------------------

def test_provenance_in_the_attrs(references):
    a = references["file-mdr"].attrs
    assert a["surface_file"] == "sur-2.sur"  # the name, not the path
    assert a["surface_file_sha256"] == hashlib.sha256(open(SUR, "rb").read()).hexdigest()
    assert a["surface_format"].startswith("sur") and a["surface_kind"] == "mdr"
    assert a["surface_nb_grid_pts"] == "563 x 484" and a["surface_window"] == "hann"
    assert a["surface_undefined_points"] == 117 and a["surface_detrend"] == "height"
    assert a["surface_measured_rms_height"] == pytest.approx(17.29e-9, rel=1e-3)
    assert "section 7" in a["surface_model"]
    assert references["file-mdr"].surface.item() == "sur-2.sur (MDR substitute)"
    assert references["file-profile"].surface.item() == "sur-2.sur (measured traces)"
    s = references["spectrum"].attrs
    assert (s["surface_hurst"], s["surface_q_r"], s["surface_q_f"]) == (0.6, 3e3, 2e4)
    assert s["surface_q_i"] == 2 * np.pi / 0.01 and s["rms_height"] == 2e-7
    for ds in references.values():
        assert all(isinstance(v, (str, int, float, np.integer, np.floating))
                   for v in ds.attrs.values())


def test_window_and_detrend_reach_the_substitute():
    ds = sweeps.sweep(surface={"file": SUR, "n": N, "window": "none", "detrend": "curvature"},
                      realizations=2, seed=1, workers=1, **GRID)
    sub = surface.substitute(SUR, n=N, window="none", detrend="curvature", seed=1)
    assert (ds.attrs["surface_window"], ds.attrs["surface_detrend"]) == ("none", "curvature")
    assert ds.attrs["rms_height"] == sub.rms_height and float(ds.gradz[0]) == sub.rms_slope


def test_netcdf_round_trip(references, tmp_path):
    for name, ds in references.items():
        path = tmp_path / f"{name}.nc"
        sweeps.save(ds, path)
        with xr.open_dataset(path, engine="h5netcdf") as back:
            back = back.load()
        _assert_bit_identical(ds, back)
        assert back.attrs == ds.attrs
        assert back.surface.item() == ds.surface.item()


# --------------------------------------------------------------------------
# Executors, chunk sizes, workers
# --------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["file-mdr", "file-profile", "spectrum"])
@pytest.mark.parametrize("how", ["serial-chunk2", "threads2-chunk1", "process2-chunk3",
                                 "default2"])
def test_executors_agree_bit_for_bit(references, name, how):
    kw = dict(surface=_surfaces()[name], realizations=R, seed=3, **GRID)
    if how == "serial-chunk2":
        ds = sweeps.sweep(**kw, executor=sweeps.SerialExecutor(), chunk_size=2)
    elif how == "threads2-chunk1":
        with ThreadPoolExecutor(2) as ex:
            ds = sweeps.sweep(**kw, executor=ex, chunk_size=1)
    elif how == "process2-chunk3":
        with ProcessPoolExecutor(2) as ex:
            ds = sweeps.sweep(**kw, executor=ex, chunk_size=3)
    else:
        ds = sweeps.sweep(**kw, workers=2)
    _assert_bit_identical(references[name], ds)


def test_dask_local_cluster_agrees_bit_for_bit(references):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        for name in ("file-mdr", "spectrum"):
            ds = sweeps.sweep(surface=_surfaces()[name], realizations=R, seed=3,
                              executor=client, chunk_size=2, **GRID)
            _assert_bit_identical(references[name], ds)


# --------------------------------------------------------------------------
# Checkpoints: the hash follows the contents, not the path
# --------------------------------------------------------------------------

def _digest(surface_kw, **kw):
    source, realizations = sweeps._surface_args.make_surface(surface=surface_kw, **kw)
    spec = sweeps._spec.make_spec(surface=source, loads={"dbar": [0.5]},
                                  velocities={"v_h": [1.0]}, material=MAT, heating=None,
                                  realizations=realizations, seed=1)
    return spec.digest(), spec.canonical()


def test_hash_follows_the_file_bytes_not_its_path(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b" / "deeper"
    b.mkdir(parents=True)
    a.mkdir()
    shutil.copy(SUR, a / "scan.sur")
    shutil.copy(SUR, b / "other-name.sur")
    here, canonical = _digest({"file": str(a / "scan.sur"), "n": N})
    there, _ = _digest({"file": str(b / "other-name.sur"), "n": N})
    assert here == there  # same bytes elsewhere, under another name
    assert canonical["file_sha256"] == hashlib.sha256(open(SUR, "rb").read()).hexdigest()
    assert str(tmp_path) not in repr(canonical)
    # one height changed: another spectrum, another sweep
    data = bytearray(open(SUR, "rb").read())
    data[-1001] ^= 0x01
    (b / "other-name.sur").write_bytes(data)
    assert _digest({"file": str(b / "other-name.sur"), "n": N})[0] != here
    # a byte that changes no height (the header's reserved space): the
    # spectrum is the same, the file is not, and the hash says so
    data = bytearray(open(SUR, "rb").read())
    data[430] ^= 0x20
    (b / "other-name.sur").write_bytes(data)
    sub_a = surface.substitute(a / "scan.sur", n=N, seed=1)
    sub_b = surface.substitute(b / "other-name.sur", n=N, seed=1)
    np.testing.assert_array_equal(sub_a.spectrum[1], sub_b.spectrum[1])
    assert _digest({"file": str(b / "other-name.sur"), "n": N})[0] != here
    # the kind and the grid are part of the sweep
    assert _digest({"file": str(a / "scan.sur"), "n": N, "kind": "profile"},
                   realizations=3)[0] != here
    assert _digest({"file": str(a / "scan.sur"), "n": N + 1})[0] != here


def test_hash_of_a_spectrum_follows_its_values():
    base, _ = _digest(dict(SPECTRUM))
    assert _digest(dict(SPECTRUM))[0] == base
    for key, value in (("hurst", 0.61), ("q_r", 3.1e3), ("q_f", 2.1e4), ("rms_height", 3e-7)):
        assert _digest({**SPECTRUM, key: value})[0] != base, key
    # the same spectrum as a table on the grid: the same sweep
    source, _ = sweeps._surface_args.make_surface(surface=dict(SPECTRUM))
    table = {"spectrum": (source.q, source.c1d), "rms_height": 2e-7, "n": N, "length": 0.01}
    assert _digest(table)[0] == base
    # physical amplitudes are another sweep than rescaled ones
    assert _digest({**table, "rms_height": None})[0] != base


def test_substitutes_of_any_seed_share_a_sweep():
    # only the spectrum of an MDR substitute enters the sweep (its own
    # profiles' seed and count do not)
    one = _digest(surface.substitute(SUR, n=N, seed=1))[0]
    other = _digest(surface.substitute(SUR, n=N, seed=2, realizations=3))[0]
    assert one == other


_KILLABLE = textwrap.dedent("""
    import sys, time
    from pyfric import Material, sweeps

    class SlowExecutor(sweeps.SerialExecutor):
        def submit(self, fn, *args, **kwargs):
            time.sleep(0.25)
            return super().submit(fn, *args, **kwargs)

    if __name__ == "__main__":
        kw = eval(sys.argv[2])
        sweeps.sweep(**kw, material=Material(10e6, 1e4), executor=SlowExecutor(),
                     chunk_size=1, checkpoint=sys.argv[1])
""")


@pytest.mark.parametrize("name", ["file-mdr", "spectrum"])
def test_kill_and_resume(tmp_path, name):
    kw = dict(surface=_surfaces()[name], dbar=GRID["dbar"], v_h=GRID["v_h"], realizations=6,
              seed=4, progress=False)
    ckpt = tmp_path / "ckpt"
    script = tmp_path / "run.py"
    script.write_text(_KILLABLE)
    proc = subprocess.Popen([sys.executable, str(script), str(ckpt), repr(kw)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if ckpt.exists() and len(list(ckpt.glob("chunk-*.npz"))) >= 2:
                break
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    done = len(list(ckpt.glob("chunk-*.npz")))
    assert 2 <= done < 6
    resumed, stats = sweeps.sweep(**kw, material=MAT, workers=2, chunk_size=1,
                                  checkpoint=ckpt, return_stats=True)
    assert (stats.from_checkpoint, stats.computed) == (done, 6 - done)
    _assert_bit_identical(sweeps.sweep(**kw, material=MAT, workers=1), resumed)


# --------------------------------------------------------------------------
# The [surface] table and the command line
# --------------------------------------------------------------------------

GRID_TOML = """\
dbar = [0.2, 1.0]
v_h = [0.1, 3.0, 100.0]
realizations = 5
seed = 3
heating = "none"
[material]
shear_modulus = 10e6
viscosity = 1e4
"""

FILE_TOML = GRID_TOML + """\
[surface]
file = "scan.sur"        # relative to this file's folder
n = 128
"""

SPECTRUM_TOML = GRID_TOML + """\
[surface]
hurst = 0.6
rms_height = 2e-7
q_r = 3e3
q_f = 2e4
n = 128
length = 0.01
"""


def _file_config(folder):
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(SUR, folder / "scan.sur")
    (folder / "sweep.toml").write_text(FILE_TOML)
    return folder / "sweep.toml"


def test_toml_surface_table_gives_the_same_dataset(references, tmp_path, monkeypatch):
    cfg = _file_config(tmp_path / "case")
    monkeypatch.chdir(tmp_path)  # the relative path is the TOML file's, not the cwd's
    kwargs = sweeps.load_config("case/sweep.toml")
    assert kwargs["surface"] == {"file": str((tmp_path / "case" / "scan.sur").resolve()),
                                 "n": 128}
    ds = sweeps.sweep(**kwargs, workers=1, progress=False)
    assert ds.attrs["surface_file"] == "scan.sur"
    np.testing.assert_array_equal(ds.mu.values, references["file-mdr"].mu.values)
    assert ds.attrs["sweep_hash"] == references["file-mdr"].attrs["sweep_hash"]
    spec_cfg = tmp_path / "spectrum.toml"
    spec_cfg.write_text(SPECTRUM_TOML)
    _assert_bit_identical(
        sweeps.sweep(**sweeps.load_config(spec_cfg), workers=1, progress=False),
        references["spectrum"])
    del cfg


def test_cli_checkpoint_moves_with_the_files(tmp_path, capsys):
    """A case folder (TOML + topography) run, moved elsewhere, resumed: every
    chunk from the checkpoint (the hash has no absolute path in it)."""
    first = _file_config(tmp_path / "one")
    ckpt = tmp_path / "ck"
    assert cli.main(["sweep", str(first), "--out", str(tmp_path / "a.nc"), "--workers", "1",
                     "--no-progress", "--checkpoint", str(ckpt)]) == 0
    capsys.readouterr()
    moved = tmp_path / "elsewhere" / "two"
    shutil.move(str(tmp_path / "one"), str(moved))
    assert cli.main(["sweep", str(moved / "sweep.toml"), "--out", str(tmp_path / "b.nc"),
                     "--workers", "1", "--no-progress", "--checkpoint", str(ckpt)]) == 0
    assert "(0 computed" in capsys.readouterr().err
    with xr.open_dataset(tmp_path / "a.nc", engine="h5netcdf") as a, \
            xr.open_dataset(tmp_path / "b.nc", engine="h5netcdf") as b:
        _assert_bit_identical(a.load(), b.load())
    # the file's contents changed: the checkpoint is another sweep's
    data = bytearray((moved / "scan.sur").read_bytes())
    data[-1001] ^= 0x01
    (moved / "scan.sur").write_bytes(data)
    assert cli.main(["sweep", str(moved / "sweep.toml"), "--out", str(tmp_path / "c.nc"),
                     "--workers", "1", "--no-progress", "--checkpoint", str(ckpt)]) == 2
    assert "different sweep" in capsys.readouterr().err
    assert not (tmp_path / "c.nc").exists()


def test_cli_scheduler_with_a_file_and_a_spectrum_surface(references, tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    configs = {"file-mdr": _file_config(tmp_path / "case"), "spectrum": tmp_path / "s.toml"}
    configs["spectrum"].write_text(SPECTRUM_TOML)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  protocol="tcp", host="127.0.0.1",
                                  dashboard_address=":0") as cluster:
        for name, cfg in configs.items():
            out, ckpt = tmp_path / f"{name}.nc", tmp_path / f"ck-{name}"
            status = cli.main(["sweep", str(cfg), "--out", str(out), "--no-progress",
                               "--scheduler", cluster.scheduler_address,
                               "--checkpoint", str(ckpt)])
            err = capsys.readouterr().err
            assert status == 0, err
            assert f"computed on {cluster.scheduler_address}" in err
            # resumed locally from the cluster's checkpoint: nothing to compute
            local = tmp_path / f"{name}-local.nc"
            assert cli.main(["sweep", str(cfg), "--out", str(local), "--no-progress",
                             "--workers", "1", "--checkpoint", str(ckpt)]) == 0
            assert "(0 computed" in capsys.readouterr().err
            for path in (out, local):
                with xr.open_dataset(path, engine="h5netcdf") as ds:
                    np.testing.assert_array_equal(ds.mu.values, references[name].mu.values)
                    assert ds.attrs["sweep_hash"] == references[name].attrs["sweep_hash"]


# --------------------------------------------------------------------------
# Bad input: ValueError naming the key, before anything runs
# --------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, match", [
    (dict(hurst=0.5, surface=SUR), "exactly one of hurst"),
    (dict(), "exactly one of hurst"),
    (dict(surface=42), "surface must be"),
    (dict(surface={"n": 64}), "exactly one of the keys"),
    (dict(surface={"file": SUR, "hurst": 0.5}), "exactly one of the keys"),
    (dict(surface={"file": SUR, "colour": "red"}), "colour"),
    (dict(surface={"file": SUR, "q_r": 1e3}), "q_r"),
    (dict(surface={"file": SUR, "kind": "raw"}), "surface.kind"),
    (dict(surface={"file": SUR, "detrend": "plane"}), "surface.detrend"),
    (dict(surface={"file": SUR, "window": "kaiser"}), "surface.window"),
    (dict(surface={"file": SUR, "n": 3}), "surface.n"),
    (dict(surface=SUR, rms_height=1e-8), "rms_height"),
    (dict(surface={"file": SUR, "n": 64}, n=65), "surface.n"),
    (dict(surface={"file": SUR, "kind": "profile"}, realizations=485), "realizations"),
    (dict(surface={"file": OPDX, "kind": "profile"}, realizations=2), "realizations"),
    (dict(surface={"file": "/nowhere/scan.sur"}), "nowhere/scan.sur"),
    (dict(surface={"hurst": 1.5}), "surface.hurst"),
    (dict(surface={"hurst": 0.5, "q_f": 10.0}), "surface.q_f"),
    (dict(surface={"hurst": 0.5, "q_r": 1e9}), "surface.q_r"),
    (dict(surface={"hurst": 0.5, "rms_height": -1.0}), "surface.rms_height"),
    (dict(surface={"hurst": 0.5, "q_i": 1e6, "q_f": 1.1e6, "n": 64}), "no power"),
    (dict(surface={"hurst": 0.5, "label": ""}), "surface.label"),
    (dict(surface={"spectrum": lambda q: -q}), "surface.spectrum"),
    (dict(surface={"spectrum": ([1.0, 2.0], [1.0])}), "surface.spectrum"),
])
def test_bad_surface_arguments_name_the_key(kwargs, match, tmp_path):
    kw = {**GRID, "realizations": 2, "workers": 1, "checkpoint": tmp_path / "ck"}
    kw.update(kwargs)
    err = FileNotFoundError if "nowhere" in match else ValueError
    with pytest.raises(err, match=match):
        sweeps.sweep(**kw)
    assert not (tmp_path / "ck").exists()  # nothing was written


def test_substitute_with_other_grid_is_refused():
    sub = surface.substitute(SUR, n=N, seed=1)
    with pytest.raises(ValueError, match="n = 64"):
        sweeps.sweep(surface=sub, n=64, realizations=1, workers=1, **GRID)
    with pytest.raises(ValueError, match="rms_height"):
        sweeps.sweep(surface=sub, rms_height=1e-8, realizations=1, workers=1, **GRID)
    traces = surface.substitute(SUR, n=N, kind="profile", realizations=3)
    with pytest.raises(ValueError, match="realizations must be <= 3"):
        sweeps.sweep(surface=traces, realizations=4, workers=1, **GRID)


@pytest.mark.parametrize("edit, key, allowed", [
    (("n = 128", "n = 2"), "surface.n", ">= 4"),
    (('file = "scan.sur"', 'file = "missing.sur"'), "surface.file", "missing.sur"),
    (('file = "scan.sur"', "file = 3"), "surface.file", "path"),
    (("n = 128", 'n = 128\nkind = "raw"'), "surface.kind", "'mdr', 'profile'"),
    (("n = 128", "n = 128\nspeed = 1"), "surface.speed", "allowed keys"),
    (("n = 128", 'n = 128\nwindow = "kaiser"'), "surface.window", "'hann', 'none'"),
    (("n = 128", "n = 128\nq_r = 1e3"), "surface.q_r", "with surface.file"),
    (("n = 128", "n = 128\nhurst = 0.5"), "surface", "exactly one"),
    (("dbar =", "hurst = 0.5\ndbar ="), "hurst", "not both"),
    (("dbar =", "n = 64\ndbar ="), "'n'", "goes in it"),
])
def test_cli_bad_surface_table_names_the_key_and_writes_nothing(tmp_path, capsys, edit, key,
                                                                allowed):
    folder = tmp_path / "case"
    cfg = _file_config(folder)
    old, new = edit
    assert old in FILE_TOML
    cfg.write_text(FILE_TOML.replace(old, new, 1))
    out, ckpt = tmp_path / "out.nc", tmp_path / "ck"
    status = cli.main(["sweep", str(cfg), "--out", str(out), "--checkpoint", str(ckpt),
                       "--no-progress"])
    err = capsys.readouterr().err
    assert status == 2
    assert key in err and allowed in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case"]


@pytest.mark.parametrize("name", ["file-mdr", "file-profile"])
def test_load_control_on_a_measured_surface_is_the_direct_one(name):
    """fbar= on a measured surface (the load branch meets section 7): the
    direct load control on the same profiles, periodic or not as the source."""
    z, dx, periodic = _direct_profiles(name)
    fbar, v_h = [1e-3, 0.3], [0.1, 30.0]
    ds = sweeps.sweep(surface=_surfaces()[name], fbar=fbar, v_h=v_h, material=MAT,
                      realizations=R, seed=3, workers=1, progress=False)
    h, g = ds.attrs["rms_height"], float(ds.gradz[0])
    for r in range(R):
        res = contact.steady_state_dimensionless(z[r], dx, fbar=fbar, v_h=v_h, material=MAT,
                                                 rms_height=h, rms_slope=g, periodic=periodic)
        np.testing.assert_array_equal(ds.mu.values[0, r], res.mu)
        np.testing.assert_array_equal(ds.indentation.values[0, r], res.indentation)
    np.testing.assert_allclose(ds.normal_force.values,
                               np.array(fbar) * 4 * MAT.shear_modulus * N * dx * h, rtol=1e-15)
