"""pyfric.sweep under load control (issue 10 item 4) and in light contact
(issue 16 item 4).

The references are direct calls of pyfric.contact on the same synthesized
profiles (realization by realization, bit for bit) and plain NumPy
reductions over the realizations selected independently (by the profile's
own minimum, not by the sweep's NaNs).
"""

import warnings
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
import xarray as xr

import pyfric
from pyfric import cli, contact, surface, sweeps

ISO = pyfric.Material(shear_modulus=10e6, viscosity=1e4)
HOT = pyfric.PAPER_MATERIAL
N, LENGTH, H = 256, 0.01, 0.5e-6
DX = LENGTH / N
# heated, so that loads fall in jumps of F_N(d) and some are met twice
LOADED = dict(hurst=[0.5, 0.8], fbar=[2e-3, 0.05, 0.6], v_h=[0.1, 8.0, 60.0, 400.0],
              material=HOT, n=N, length=LENGTH, rms_height=H, realizations=6, seed=21,
              progress=False)
PER_REALIZATION = {"mu": "mu", "F_N": "normal_force", "F_x": "tangential_force",
                   "contact_fraction": "contact_fraction", "gradz_cont": "contact_rms_slope",
                   "mean_dT": "mean_temperature_rise", "max_dT": "max_temperature_rise",
                   "indentation": "indentation", "load_attained": "load_attained",
                   "load_ambiguous": "load_ambiguous"}


def _quiet_sweep(**kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the heated flags' summary
        return sweeps.sweep(**kw)


@pytest.fixture(scope="module")
def loaded():
    return _quiet_sweep(**LOADED, workers=1)


def _assert_bit_identical(a, b):
    assert a.identical(b)
    for name in a.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def _direct(hurst, realizations, seed, n=N, **kw):
    """steady_state_dimensionless(fbar=...) on each synthesized realization."""
    gradz = surface.rms_slope_exact(n, LENGTH, H, hurst)
    z = surface.self_affine(n, LENGTH, H, hurst, realizations=realizations, seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return [contact.steady_state_dimensionless(zr, LENGTH / n, rms_height=H,
                                                   rms_slope=gradz, **kw) for zr in z]


# ------------------------------------------------------------- load control

def test_load_sweep_equals_direct_load_control(loaded):
    ds = loaded
    assert ds.mu.dims == ("hurst", "realization", "fbar", "v_h")
    assert ds.attrs["control"] == "load" and ds.attrs["load_axis"] == "fbar"
    assert ds.normal_force.attrs["units"] == "N" and ds.indentation.attrs["units"] == "m"
    np.testing.assert_allclose(ds.normal_force.values,
                               np.array(LOADED["fbar"]) * 4 * HOT.shear_modulus * LENGTH * H,
                               rtol=1e-15)
    for ih, hurst in enumerate(LOADED["hurst"]):
        res = _direct(hurst, LOADED["realizations"], LOADED["seed"], fbar=LOADED["fbar"],
                      v_h=LOADED["v_h"], material=HOT)
        np.testing.assert_array_equal(ds.normal_force.values, res[0].requested_normal_force)
        for name, attr in PER_REALIZATION.items():
            per = np.stack([getattr(r, attr) for r in res])
            np.testing.assert_array_equal(ds[name].values[ih], per, err_msg=name)
        # every realization touches under a positive load; the ensemble of
        # the d found is the plain mean and standard error of the direct ones
        assert np.all(ds.n_contact.values[ih] == LOADED["realizations"])
        d = np.stack([r.indentation for r in res])
        np.testing.assert_allclose(ds.indentation_mean.values[ih], d.mean(axis=0), rtol=1e-14)
        np.testing.assert_allclose(ds.indentation_sem.values[ih],
                                   d.std(axis=0, ddof=1) / np.sqrt(d.shape[0]), rtol=1e-12)
        for flag, count in (("load_attained", "n_load_attained"),
                            ("load_ambiguous", "n_load_ambiguous")):
            per = np.stack([getattr(r, flag) for r in res])
            np.testing.assert_array_equal(ds[count].values[ih], per.sum(axis=0))
            assert ds[flag].dtype == bool and f"{flag}_mean" not in ds
    # the heated case is not trivial: some loads jump, some are met twice
    assert 0 < ds.n_load_attained.sum() < ds.load_attained.size
    assert ds.n_load_ambiguous.sum() > 0


def test_heated_flags_warn_once_isothermal_never():
    kw = {**LOADED, "hurst": [0.8], "realizations": 3}
    with pytest.warns(RuntimeWarning, match="pyfric.sweep") as record:
        ds = sweeps.sweep(**kw, workers=1)
    assert len(record) == 1  # not one per realization from the workers
    missed = ds.load_attained.size - int(ds.n_load_attained.sum())
    assert f"{missed} do not attain" in str(record[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        iso = sweeps.sweep(**{**kw, "material": ISO}, workers=1)
    assert iso.load_attained.all() and not iso.load_ambiguous.any()
    assert "mean_dT" not in iso
    np.testing.assert_allclose(iso.F_N.values, np.broadcast_to(
        iso.normal_force.values[:, None], iso.F_N.shape), rtol=1e-10)


def test_normal_force_axis_equals_fbar_axis(loaded):
    """normal_force in N is the fbar axis times 4 G L h, labelled by it."""
    forces = loaded.normal_force.values
    ds = _quiet_sweep(**{**LOADED, "fbar": None, "hurst": [0.8]}, normal_force=forces,
                      workers=1)
    assert ds.mu.dims == ("hurst", "realization", "normal_force", "v_h")
    np.testing.assert_allclose(ds.fbar.values, LOADED["fbar"], rtol=1e-14)
    same = loaded.sel(hurst=[0.8])
    for name in PER_REALIZATION:
        np.testing.assert_array_equal(ds[name].values, same[name].values, err_msg=name)
    v0 = loaded.v0.values[1]
    si = _quiet_sweep(**{**LOADED, "fbar": None, "v_h": None, "hurst": [0.8]},
                      normal_force=forces, velocity=v0, workers=1)
    assert si.mu.dims == ("hurst", "realization", "normal_force", "v0")
    np.testing.assert_array_equal(si.indentation.values, same.indentation.values)


@pytest.mark.parametrize("how", ["serial-chunk2", "threads2-chunk1", "process2-chunk4",
                                 "default2"])
def test_load_sweep_executors_agree_bit_for_bit(loaded, how):
    if how == "serial-chunk2":
        ds = _quiet_sweep(**LOADED, executor=sweeps.SerialExecutor(), chunk_size=2)
    elif how == "threads2-chunk1":
        with ThreadPoolExecutor(2) as ex:
            ds = _quiet_sweep(**LOADED, executor=ex, chunk_size=1)
    elif how == "process2-chunk4":
        with ProcessPoolExecutor(2) as ex:
            ds = _quiet_sweep(**LOADED, executor=ex, chunk_size=4)
    else:
        ds = _quiet_sweep(**LOADED, workers=2)
    _assert_bit_identical(loaded, ds)


def test_load_sweep_checkpoint_resumes_and_is_its_own(loaded, tmp_path):
    ckpt = tmp_path / "ck"
    first, s1 = _quiet_sweep(**LOADED, workers=1, chunk_size=2, checkpoint=ckpt,
                             return_stats=True)
    _assert_bit_identical(loaded, first)
    files = sorted(ckpt.glob("chunk-*.npz"))
    assert len(files) == s1.chunks == 6
    files[0].unlink()                                       # lost
    files[1].write_bytes(files[1].read_bytes()[:100])       # cut short
    again, s2 = _quiet_sweep(**LOADED, workers=2, checkpoint=ckpt, return_stats=True)
    assert (s2.computed, s2.from_checkpoint) == (2, 4)
    assert {sweeps._chunk_name(*c) for c in s2.computed_chunks} == {files[0].name,
                                                                   files[1].name}
    _assert_bit_identical(loaded, again)
    # the same numbers as indentations are another sweep: refused
    with pytest.raises(ValueError, match="different sweep"):
        sweeps.sweep(**{**LOADED, "fbar": None, "material": ISO}, dbar=LOADED["fbar"],
                     workers=1, checkpoint=ckpt)


def test_load_sweep_netcdf_round_trip(loaded, tmp_path):
    path = tmp_path / "load.nc"
    sweeps.save(loaded, path)
    with xr.open_dataset(path, engine="h5netcdf") as back:
        back = back.load()
    _assert_bit_identical(loaded, back)
    assert back.load_attained.dtype == bool


def test_load_controlled_state_to_dataset_reads_like_a_sweep(loaded):
    """One realization, load-controlled directly and labelled by to_dataset,
    against the same realization of a sweep over normal_force and velocity."""
    forces, v0 = loaded.normal_force.values, loaded.v0.values[0]
    sw = _quiet_sweep(**{**LOADED, "fbar": None, "v_h": None, "hurst": [0.5]},
                      normal_force=forces, velocity=v0, workers=1)
    z = surface.self_affine(N, LENGTH, H, 0.5, realizations=3, seed=LOADED["seed"])[2]
    gradz = surface.rms_slope_exact(N, LENGTH, H, 0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        state = contact.steady_state_at_load(z, DX, forces, v0, HOT)
    one = state.to_dataset(rms_height=H, rms_slope=gradz, material=HOT)
    expected = sw.isel(hurst=0, realization=2)
    per_realization = [v for v in sw.data_vars if "realization" in sw[v].dims]
    assert sorted(one.data_vars) == sorted(per_realization)
    assert one.attrs["control"] == "load"
    for name in one.data_vars:
        assert one[name].dims == ("normal_force", "v0")
        np.testing.assert_array_equal(one[name].values, expected[name].values, err_msg=name)
        assert one[name].attrs == sw[name].attrs, name
    for name in ("normal_force", "fbar", "v0", "v_h", "gradz"):
        np.testing.assert_array_equal(one[name].values, expected[name].values, err_msg=name)
        assert one[name].attrs["units"] == sw[name].attrs["units"], name
    bare = state.to_dataset()
    assert set(bare.coords) == {"normal_force", "v0"} and "fbar" not in bare


@pytest.mark.parametrize("kwargs, match", [
    (dict(fbar=[0.1, 0.0]), "fbar"),
    (dict(fbar=[-1.0]), "fbar"),
    (dict(fbar=[np.nan]), "fbar"),
    (dict(normal_force=[np.inf]), "normal_force"),
    (dict(normal_force=[0.0]), "normal_force"),
    (dict(fbar=[0.1], dbar=[0.1]), "exactly one"),
    (dict(fbar=[0.1], normal_force=[0.1]), "exactly one"),
])
def test_bad_load_axes(kwargs, match, monkeypatch):
    from pyfric.sweeps import _sweep

    def boom(*a, **k):
        raise AssertionError("chunks ran with invalid input")

    monkeypatch.setattr(_sweep, "_run_chunks", boom)
    with pytest.raises(ValueError, match=match):
        sweeps.sweep(hurst=0.5, v_h=[1.0], material=ISO, n=64, realizations=1, **kwargs)


# ------------------------------------------------------------- TOML and CLI

LOAD_TOML = """\
hurst = [0.5, 0.8]
fbar = [2e-3, 0.05, 0.6]
v_h = [0.1, 8.0, 60.0, 400.0]
n = 256
realizations = 6
seed = 21
"""


def test_cli_load_sweep_writes_netcdf(loaded, tmp_path, capsys):
    cfg = tmp_path / "load.toml"
    cfg.write_text(LOAD_TOML)                    # the default material: PAPER_MATERIAL
    out = tmp_path / "load.nc"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        status = cli.main(["sweep", str(cfg), "--out", str(out), "--workers", "2",
                           "--no-progress", "--checkpoint", str(tmp_path / "ck")])
    assert status == 0, capsys.readouterr().err
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        _assert_bit_identical(loaded, ds.load())
    forces = loaded.normal_force.values
    cfg.write_text(LOAD_TOML.replace("fbar = [2e-3, 0.05, 0.6]",
                                     f"normal_force = {[float(x) for x in forces]!r}")
                   .replace("hurst = [0.5, 0.8]", "hurst = 0.8"))
    kwargs = sweeps.load_config(cfg)
    assert kwargs["normal_force"] == list(forces) and "fbar" not in kwargs


def test_cli_load_sweep_on_a_scheduler(loaded, tmp_path, capsys):
    """--scheduler: the chunks of a load sweep on a Dask cluster (in-process
    workers over TCP; worker processes are covered by the process pool
    above: a Spec names its load axis by key, nothing else is pickled)."""
    distributed = pytest.importorskip("distributed")
    cfg = tmp_path / "load.toml"
    cfg.write_text(LOAD_TOML)
    out = tmp_path / "cluster.nc"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  protocol="tcp", host="127.0.0.1",
                                  dashboard_address=":0") as cluster:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            status = cli.main(["sweep", str(cfg), "--out", str(out), "--no-progress",
                               "--scheduler", cluster.scheduler_address])
        assert status == 0, capsys.readouterr().err
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        _assert_bit_identical(loaded, ds.load())


@pytest.mark.parametrize("edit, key, allowed", [
    (("fbar = [2e-3, 0.05, 0.6]", "fbar = [2e-3, 0.0]"), "fbar", "> 0"),
    (("fbar = [2e-3, 0.05, 0.6]", "normal_force = -1e-3"), "normal_force", "> 0 (N)"),
    (("fbar = [2e-3, 0.05, 0.6]", "fbar = 0.1\ndbar = 0.1"), "fbar", "exactly one"),
    (("fbar = [2e-3, 0.05, 0.6]", "fbar = 'light'"), "fbar", "> 0"),
])
def test_cli_bad_load_toml(tmp_path, capsys, edit, key, allowed):
    old, new = edit
    cfg = tmp_path / "bad.toml"
    cfg.write_text(LOAD_TOML.replace(old, new))
    status = cli.main(["sweep", str(cfg), "--out", str(tmp_path / "out.nc"),
                       "--checkpoint", str(tmp_path / "ck"), "--no-progress"])
    err = capsys.readouterr().err
    assert status == 2 and key in err and allowed in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_toml_accepts_negative_indentations(tmp_path):
    cfg = tmp_path / "light.toml"
    cfg.write_text(LOAD_TOML.replace("fbar = [2e-3, 0.05, 0.6]", "dbar = [-2.5, -1.0, 0.5]"))
    assert sweeps.load_config(cfg)["dbar"] == [-2.5, -1.0, 0.5]


# ------------------------------------- light contact: the no-contact paths

def test_light_contact_means_run_over_the_realizations_in_contact():
    """Issue 16 item 4.  Indentations between the deepest points of the
    realizations: realization r touches iff d > min z0_r (docs/model.md
    section 6), so each d has a known set of realizations in contact, here
    from none over one (no standard error) to all.  mu and gradz_cont are
    NaN without contact; their mean and standard error run over the
    realizations in contact only, and n_contact counts them.  Forces and
    the contact fraction (0 without contact) average over all."""
    hurst, realizations, seed = 0.6, 9, 4
    z = surface.self_affine(N, LENGTH, H, hurst, realizations=realizations, seed=seed)
    lowest = np.sort(z.min(axis=1))
    between = 0.5 * (lowest[:-1] + lowest[1:])          # k + 1 realizations below each
    d = np.concatenate([[lowest[0] - 0.1 * H], between[[0, 1, 4]], [3 * H]])
    v0 = np.array([0.0, 1e-3, 0.3])
    ds = sweeps.sweep(hurst=hurst, indentation=d, velocity=v0, material=ISO, n=N,
                      realizations=realizations, seed=seed, workers=1, progress=False,
                      chunk_size=4)
    touching = d[None, :] > z.min(axis=1)[:, None]      # (realization, d)
    k = touching.sum(axis=0)
    np.testing.assert_array_equal(k, [0, 1, 2, 5, 9])
    np.testing.assert_array_equal(ds.n_contact.values[0], np.repeat(k[:, None], 3, axis=1))
    per = [contact.steady_state(zr, DX, d, v0, ISO) for zr in z]
    for name, attr in (("mu", "mu"), ("gradz_cont", "contact_rms_slope")):
        values = np.stack([getattr(r, attr) for r in per])       # (realization, d, v0)
        assert np.array_equal(np.isnan(values), ~np.repeat(touching[:, :, None], 3, axis=2))
        mean = ds[f"{name}_mean"].values[0]
        sem = ds[f"{name}_sem"].values[0]
        for j in range(d.size):
            inside = values[touching[:, j], j]                   # (k_j, v0)
            if k[j] == 0:
                assert np.all(np.isnan(mean[j])) and np.all(np.isnan(sem[j]))
                continue
            np.testing.assert_allclose(mean[j], inside.mean(axis=0), rtol=1e-14, err_msg=name)
            if k[j] == 1:
                assert np.all(np.isnan(sem[j]))
            else:
                np.testing.assert_allclose(sem[j], inside.std(axis=0, ddof=1) / np.sqrt(k[j]),
                                           rtol=1e-12, err_msg=name)
    for name, attr in (("F_N", "normal_force"), ("contact_fraction", "contact_fraction")):
        values = np.stack([getattr(r, attr) for r in per])
        assert np.all(values[~touching] == 0)
        np.testing.assert_allclose(ds[f"{name}_mean"].values[0], values.mean(axis=0),
                                   rtol=1e-14, atol=0)
        np.testing.assert_allclose(ds[f"{name}_sem"].values[0],
                                   values.std(axis=0, ddof=1) / np.sqrt(realizations),
                                   rtol=1e-12, atol=0)
