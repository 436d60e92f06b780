"""Monte Carlo and sweeps: the same results bit for bit whatever the executor (serial, the
C++ threads, processes, a Dask LocalCluster) and the chunking; each Monte Carlo case is
the single closed-loop run with its own seeds; failed cases are marked and the rest
complete."""
from __future__ import annotations

import numpy as np
import pytest

import simmodheli as smh
from simmodheli import batch, control, maneuvers, montecarlo, sweep, wind
from simmodheli.uncertainty import Uncertainty

xr = pytest.importorskip("xarray")

T_FINAL = 1.0  # 50 samples: short runs, the whole machinery
UNCERTAIN = {"mass": {"dist": "normal", "std": 0.05, "relative": True},
             "Ixx": {"dist": "normal", "std": 0.10, "relative": True},
             "mr_hinge_stiffness": {"dist": "normal", "std": 0.20, "relative": True}}
NOISE = {"u": 0.02, "psi": 0.002, "z": 0.01}


@pytest.fixture(scope="module")
def setup():
    heli = smh.Helicopter()
    lq = control.design_lq(heli, heli.trim(speed=2.0))
    man = maneuvers.paper_maneuver(t_level=0.2, t_climb=0.3, t_hold=0.2, t_accelerate=0.2, t_final=T_FINAL)
    gust = wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0, wind_20ft=5.0)
    return heli, lq, man, gust


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(processes=True, n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                       dashboard_address=None, silence_logs=50)
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def run(setup, executor="serial", n=5, **kw):
    heli, lq, man, gust = setup
    args = dict(uncertain=UNCERTAIN, noise=NOISE, wind=gust, seed=11, accuracy="fast", progress=False)
    args.update(kw)
    return montecarlo.closed_loop(heli, lq, man, n, executor=executor, **args)


@pytest.fixture(scope="module")
def reference(setup):
    return run(setup, "serial", chunk_size=5)


def test_dataset_layout(setup, reference):
    heli, _, _, _ = setup
    ds = reference
    assert dict(ds.sizes) == {"case": 5, "time": 51, "channel": 4, "input": 4}
    assert list(ds.channel.values) == ["z", "psi", "u", "v"]
    for name in list(heli.state_names) + list(heli.input_names) + ["z_c", "psi_c", "u_c", "v_c", "e_z", "e_v"]:
        assert ds[name].dims == ("case", "time"), name
    for key in UNCERTAIN:
        assert ds[key].dims == ("case",) and key in ds.coords
    assert ds.success.all() and ds.samples.min() == 50
    assert np.allclose(ds.mass, heli.params.mass, rtol=0.25) and ds.mass.std() > 0
    assert ds.max_abs_error.dims == ("case", "channel") and ds.saturation_fraction.dims == ("case", "input")
    # The metrics are those of the series: reference minus the true state.
    e = ds.z_c - ds.z
    assert np.array_equal(ds.e_z, e)
    assert np.allclose(ds.max_abs_error.sel(channel="z"), np.abs(e).max("time"), rtol=0, atol=0)
    assert np.allclose(ds.rms_error.sel(channel="u"), np.sqrt(((ds.u_c - ds.u) ** 2).mean("time")))
    assert np.array_equal(ds.saturation_fraction, ds.saturated.mean("time"))
    assert ds.attrs["seed_entropy"] == "11"


def test_identical_whatever_the_executor_and_chunking(setup, reference, dask_client):
    for executor, kw in [("serial", dict(chunk_size=1)), ("threads", dict(chunk_size=3, threads=2)),
                         ("threads", dict(chunk_size=5, threads=1)), ("processes", dict(chunk_size=2, workers=2)),
                         (dask_client, dict(chunk_size=1)), (dask_client, dict(chunk_size=4))]:
        ds = run(setup, executor, **kw)
        assert ds.identical(reference), (executor, kw)


def test_the_default_preset_identical_whatever_the_executor(setup, dask_client):
    """The error-controlled default under the command line's sensor noise doubles its steps
    (more than one a sample) and stays bit for bit the same on every executor and thread count."""
    from simmodheli.cli.montecarlo import DEFAULT_NOISE

    default = dict(accuracy=montecarlo.DEFAULT_ACCURACY, noise=DEFAULT_NOISE)
    ref = run(setup, "serial", n=4, chunk_size=4, **default)
    assert float((ref.steps / ref.samples).mean()) > 1.2
    for executor, kw in [("threads", dict(chunk_size=1, threads=2)), ("processes", dict(chunk_size=2, workers=2)),
                         (dask_client, dict(chunk_size=3))]:
        assert run(setup, executor, n=4, **kw, **default).identical(ref), (executor, kw)


def test_every_model_option_on_every_executor(setup, dask_client):
    """A governed rotor speed with the ground: processes and Dask workers rebuild the
    unpickled Helicopter with all its options (tests/python/test_batch_options.py checks
    serial and threads against the single runs)."""
    _, _, man, gust = setup
    heli = smh.Helicopter(rotor_speed="governed", ground=True)
    start = heli.trim(speed=2.0, altitude=1.0)
    lq = control.design_lq(heli, start)
    args = dict(uncertain=UNCERTAIN, noise=NOISE, wind=gust, seed=2, accuracy="fast", progress=False, x0=start.x,
                u0=start.u, outputs=["z", "omega", "theta0"])
    ref = montecarlo.closed_loop(heli, lq, man, 3, executor="serial", **args)
    assert ref.success.all() and "omega" in ref
    for executor, kw in [("processes", dict(chunk_size=2, workers=2)), (dask_client, dict(chunk_size=1))]:
        assert montecarlo.closed_loop(heli, lq, man, 3, executor=executor, **kw, **args).identical(ref), executor


def test_each_case_is_its_single_run(setup, reference):
    heli, lq, man, gust = setup
    unc = Uncertainty(UNCERTAIN, heli.params)
    for i in (0, 3):
        param_seed, run_seed = montecarlo.case_seeds(reference, i)
        assert montecarlo.case_seeds(11, i)[1].spawn_key == run_seed.spawn_key
        h = smh.Helicopter(heli.params.replace(**unc.sample_values(np.random.default_rng(param_seed))))
        res = control.simulate_closed_loop(h, lq, man, T_FINAL, seed=run_seed, noise=NOISE, wind=gust, accuracy="fast")
        assert float(reference.mass[i]) == h.params.mass
        for name in heli.state_names:
            assert np.array_equal(res[name], reference[name][i]), name
        for name in heli.input_names + ("z_c", "psi_c"):
            assert np.array_equal(res[name], reference[name][i]), name
        assert int(reference.steps[i]) == res.stats["steps"]


def test_failed_cases_are_marked_and_the_others_complete(setup):
    heli, lq, man, _ = setup
    # A relative offset in [-1.6, 0.4]: the draws below -1 give a negative mass.
    bad = {"mass": {"dist": "uniform", "low": -1.6, "high": 0.4, "relative": True}}
    ds = montecarlo.closed_loop(heli, lq, man, 8, uncertain=bad, seed=3, accuracy="fast", progress=False,
                                outputs=["z", "theta0"], executor="threads", chunk_size=3)
    failed = ~ds.success.values
    negative = ds.mass.values <= 0
    assert negative.any() and (~failed).any()
    assert np.all(failed[negative])  # (a tiny positive mass may fail too: no trim)
    for i in np.flatnonzero(negative):
        assert ds.message[i].item().startswith("model: HelicopterParameters: mass = -")
        assert np.all(np.isnan(ds.z[i])) and np.all(np.isnan(ds.max_abs_error[i]))
    for i in np.flatnonzero(~failed):
        assert np.all(np.isfinite(ds.z[i])) and ds.message[i].item() == "the loop reached the end time"
    assert set(ds.data_vars) >= {"z", "theta0", "max_abs_error"} and "u" not in ds.data_vars


def test_netcdf_round_trip_and_progress(setup, reference, tmp_path, capsys):
    path = tmp_path / "mc.nc"
    reference.to_netcdf(path)
    with xr.open_dataset(path) as back:
        assert back.load().identical(reference)
    run(setup, "serial", n=2, progress=True)
    assert "Monte Carlo" in capsys.readouterr().err
    run(setup, "serial", n=2)  # progress=False
    assert capsys.readouterr().err == ""


def test_bad_input_is_named(setup):
    heli, lq, man, _ = setup
    with pytest.raises(ValueError, match="n = 0"):
        montecarlo.closed_loop(heli, lq, man, 0)
    with pytest.raises(ValueError, match="masss"):
        montecarlo.closed_loop(heli, lq, man, 2, uncertain={"masss": {"dist": "normal", "std": 0.1}})
    with pytest.raises(ValueError, match="executor"):
        montecarlo.closed_loop(heli, lq, man, 2, executor="gpu")
    with pytest.raises(ValueError, match="outputs"):
        montecarlo.closed_loop(heli, lq, man, 2, outputs=["altitude"])
    with pytest.raises(ValueError, match="noise"):
        montecarlo.closed_loop(heli, lq, man, 2, noise={"speed": 0.1})


def test_batch_runner_open_loop_and_trims_equal_single_runs(setup):
    heli, _, _, _ = setup
    tp = heli.trim(speed=3.0)
    masses = [8.0, 8.3, 8.6]
    out = batch.simulate(heli, tp.x, 0.2, tp.u, np.linspace(0.0, 0.2, 5), parameters={"mass": masses}, threads=2)
    tb = batch.trim(heli, {"speed": [0.0, 3.0, 6.0]}, parameters={"mass": masses}, jacobians=True)
    for k, m in enumerate(masses):
        h = heli.replace(mass=m)
        assert np.array_equal(out["x"][k], smh.simulate(h, tp.x, 0.2, tp.u, t_eval=np.linspace(0.0, 0.2, 5)).x)
        t = h.trim(speed=3.0 * k)
        assert np.array_equal(tb.x[k], t.x) and np.array_equal(tb.u[k], t.u)
        assert np.array_equal(tb.A[k], h.jacobian(t.x, t.u)[0])
    bad = batch.trim(heli, {"speed": [0.0, 1.0]}, parameters={"mass": [8.0, -1.0]})
    assert list(bad.success) == [True, False] and "mass = -1" in bad.message[1] and np.all(np.isnan(bad.x[1]))


def test_sweep_trim_and_modes_equal_the_single_analyses(setup, dask_client):
    heli, _, _, _ = setup
    p = heli.params
    axes = {"mixer_l1": [0.018, 0.030], "speed": [0.0, 4.0]}
    ds = sweep.grid(p, axes, "modes", executor="threads")
    assert dict(ds.sizes) == {"mixer_l1": 2, "speed": 2, "mode": 18}
    for i, l1 in enumerate(axes["mixer_l1"]):
        for j, v in enumerate(axes["speed"]):
            h = smh.Helicopter(p.replace(mixer_l1=l1))
            tp = h.trim(speed=v)
            assert np.array_equal(ds.theta0[i, j], tp.u[0]) and np.array_equal(ds.beta0[i, j], tp["beta0"])
            modes = h.linearize(tp).modes()
            lam = ds.eigenvalue[i, j].values
            assert sum(2 if m.oscillatory else 1 for m in modes) == lam.size
            assert np.all(np.diff(lam.real) <= 0)  # most unstable first
            for m in modes:
                k = int(np.flatnonzero(lam == m.eigenvalue)[0])
                assert ds.mode_name[i, j, k].item() == m.name and ds.mode_motion[i, j, k].item() == m.motion
                assert ds.mode_kind[i, j, k].item() == m.kind
    for executor in ("serial", dask_client):
        assert sweep.grid(p, axes, "modes", executor=executor, chunk_size=1).identical(ds)


def test_fig12_is_one_call(setup):
    """The paper's Fig. 12 (the hover phugoid as the bar's parameters change): one call
    per locus gives reproduce's numbers."""
    from simmodheli import reproduce

    p = setup[0].params
    values = np.linspace(*reproduce.SWEEPS["flybar_R2"], 3)
    ds = sweep.grid(p, {"flybar_R2": values}, "modes")
    phugoid = ds.eigenvalue.where((ds.mode_motion == "phugoid") & (ds.eigenvalue.imag >= 0))
    best = phugoid.isel(mode=phugoid.real.fillna(-np.inf).argmax("mode"))
    for k, v in enumerate(values):
        assert best.values[k] == reproduce.hover_phugoid(smh.Helicopter(p.replace(flybar_R2=float(v)))).eigenvalue


def test_sweep_zipped_axis_and_callable_with_a_failure(setup):
    p = setup[0].params
    r2 = np.array([0.40, 0.50])
    span = p.flybar_R2 - p.flybar_R1
    ds = sweep.grid(p, {("flybar_R2", "flybar_R1"): np.column_stack([r2, r2 - span])}, "trim", executor="serial")
    assert ds.theta0.dims == ("flybar_R2",) and np.allclose(ds.flybar_R1, r2 - span)
    assert ds.beta0_dot.attrs["units"] == "rad/s" and ds.z.attrs["units"] == "m"  # the state table's

    def analysis(heli, point):
        if point["mass"] > 9.5:
            raise RuntimeError("too heavy for this test")
        return {"lock": heli.lock_numbers()["main_rotor"], "collective": heli.trim(speed=point["speed"]).u[0],
                "pair": np.array([point["mass"], point["speed"]])}

    out = sweep.grid(p, {"mass": [8.0, 10.0], "speed": [0.0, 2.0]}, analysis, executor="threads")
    assert list(out.success.values.ravel()) == [True, True, False, False]
    assert "too heavy" in out.message[1, 0].item()
    assert out.pair.dims == ("mass", "speed", "pair_dim0") and np.array_equal(out.pair[0, 1], [8.0, 2.0])
    assert np.isnan(out.collective[1, 1])
    assert out.collective[0, 1] == smh.Helicopter(p.replace(mass=8.0)).trim(speed=2.0).u[0]
    assert sweep.grid(p, {"mass": [8.0, 10.0], "speed": [0.0, 2.0]}, analysis, executor="serial").identical(out)
    with pytest.raises(ValueError, match="speeed"):
        sweep.grid(p, {"speeed": [1.0]}, "trim")


def test_montecarlo_command(tmp_path, dask_client, capsys):
    from simmodheli import cli

    out = tmp_path / "mc"
    rc = cli.main(["montecarlo", "--n", "3", "--out", str(out), "--seed", "4", "--accuracy", "fast"])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "3 completed, 0 failed" in text
    with xr.open_dataset(out / "montecarlo.nc") as ds:
        ds = ds.load()
    assert ds.sizes["case"] == 3 and ds.success.all() and {"mass", "Izz", "mr_hinge_stiffness"} <= set(ds.coords)
    rows = (out / "montecarlo_metrics.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("case [-],success [-],samples [-],steps [-],mass [kg]")
    assert "max_abs_error_z [m]" in rows[0] and rows[1].endswith("the loop reached the end time")
    for png in ("montecarlo_envelopes.png", "montecarlo_histograms.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The same flights on the Dask cluster, by its scheduler's address.
    rc = cli.main(["montecarlo", "--n", "3", "--out", str(tmp_path / "dask"), "--seed", "4", "--accuracy", "fast",
                   "--scheduler", dask_client.scheduler.address])
    assert rc == 0
    with xr.open_dataset(tmp_path / "dask" / "montecarlo.nc") as other:
        assert other.load().identical(ds)
    # The drivetrain flies too (the batch carries every model option).
    rc = cli.main(["montecarlo", "--n", "2", "--out", str(tmp_path / "gov"), "--seed", "4", "--accuracy", "fast",
                   "--rotor-speed", "governed", "--executor", "serial"])
    assert rc == 0
    with xr.open_dataset(tmp_path / "gov" / "montecarlo.nc") as gov:
        assert gov.attrs["rotor_speed"] == "governed" and gov.success.all()
        # Each state's unit is its row's in the state table (omega once came out as "rad").
        assert gov["omega"].attrs["units"] == "rad/s" and gov["u"].attrs["units"] == "m/s"
    assert cli.main(["montecarlo", "--n", "0", "--out", str(out)]) == 2
    assert "--n 0" in capsys.readouterr().err


def test_processes_need_picklable_arguments(setup):
    p = setup[0].params
    with pytest.raises(ValueError, match="does not pickle"):
        sweep.grid(p, {"mass": [8.0, 9.0]}, lambda heli, point: {"m": heli.params.mass}, executor="processes")
