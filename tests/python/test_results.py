"""Single-run results as Datasets and DataFrames named, unit-labelled and attributed as the
Monte Carlo and sweep Datasets; the tracking error under one definition; the sampled wind
in the result; one-line reprs; TrimPoint's inputs as an array."""
from __future__ import annotations

import sys

import numpy as np
import pytest

import simmodheli as smh
from simmodheli import control, montecarlo, sweep
from test_montecarlo import NOISE, T_FINAL, setup  # noqa: F401 - the Monte Carlo tests' model, design and flight

xr = pytest.importorskip("xarray")


@pytest.fixture(scope="module")
def noisy(setup):
    heli, lq, man, gust = setup
    return control.simulate_closed_loop(heli, lq, man, T_FINAL, seed=3, noise=NOISE, wind=gust, accuracy="fast")


def test_closed_loop_dataset_is_a_monte_carlo_case(setup):
    """Case 0 of a Monte Carlo run is the single run with its seed: the single run's Dataset
    has every series of the case under the same name, with the same values, units and long
    names, and the same metrics."""
    heli, lq, man, gust = setup
    mc = montecarlo.closed_loop(heli, lq, man, 1, noise=NOISE, wind=gust, seed=5, accuracy="fast",
                                executor="serial", progress=False)
    _, run_seed = montecarlo.case_seeds(mc, 0)
    ds = control.simulate_closed_loop(heli, lq, man, T_FINAL, seed=run_seed, noise=NOISE, wind=gust,
                                      accuracy="fast").to_xarray()
    case = mc.isel(case=0)
    for name, var in case.data_vars.items():
        assert name in ds, name
        assert ds[name].dims == var.dims, name
        assert ds[name].attrs == var.attrs, name
        if var.dtype.kind == "f":
            assert np.allclose(ds[name].values, var.values, rtol=1e-12, atol=1e-12, equal_nan=True), name
        else:
            assert np.array_equal(ds[name].values, var.values), name
    assert ds.time.attrs == mc.time.attrs == {"units": "s"}
    assert list(ds.channel.values) == list(mc.channel.values)
    assert list(ds.input.values) == list(mc.input.values)
    for key in ("title", "simmodheli_version", "model", "controller", "maneuver", "accuracy", "noise", "wind"):
        assert key in ds.attrs, key
    assert ds.attrs["model"] == mc.attrs["model"] and ds.attrs["maneuver"] == mc.attrs["maneuver"]


def test_units_come_from_the_state_table(setup, noisy):
    heli = setup[0]
    ds = noisy.to_xarray()
    for name, unit in zip(heli.state_names, heli.state_units):
        assert ds[name].attrs["units"] == unit, name
    assert ds.e_psi.attrs["units"] == "rad" and ds.z_c.attrs["units"] == "m" and ds.e_u.attrs["units"] == "m/s"
    assert ds.theta0.attrs["units"] == "rad"


def test_error_is_the_tracking_error_of_the_true_state(setup, noisy):
    """r.error, r["e_z"]... and the Dataset's e_z... are reference minus the true state (the
    Monte Carlo convention); r.measured_error, the controller's, differs by the noise."""
    heli = setup[0]
    r = noisy
    tracked = np.array([r[c] for c in control.TRACKED])
    e = r.references - tracked
    e[1] = np.arctan2(np.sin(e[1]), np.cos(e[1]))
    assert np.allclose(r.error, e, rtol=0, atol=1e-12)
    for k, name in enumerate(("e_z", "e_psi", "e_u", "e_v")):
        assert np.array_equal(r[name], r.error[k])
    # The controller saw the measurement x + noise (the last sample reuses the last draw).
    noise = r["sensor_noise"][[heli.state_index(c) for c in control.TRACKED]]
    assert np.allclose(r.measured_error, r.error - noise, rtol=0, atol=1e-9)
    assert np.max(np.abs(r.measured_error - r.error)) > 1e-3  # the two differ under noise
    m = r.metrics()
    assert np.allclose(m["max_abs_error"], np.abs(r.error).max(axis=1))
    assert np.allclose(m["saturation_fraction"], r["saturated"].mean(axis=1))


def test_the_sampled_wind_is_in_the_result(setup):
    heli, lq, man, gust = setup
    r = control.simulate_closed_loop(heli, lq, man, T_FINAL, seed=7, wind=gust, accuracy="fast")
    times = np.arange(r.t.size) * lq.sample_time
    expected = gust.sample(times, np.random.default_rng(7))  # no noise: the wind is the first draw
    assert r.wind.shape == (3, r.t.size)
    assert np.array_equal(r.wind, expected)
    ds = r.to_xarray()
    assert ds.wind.dims == ("ned", "time") and ds.wind.attrs["units"] == "m/s"
    assert list(ds.ned.values) == ["north", "east", "down"]
    # Held over each sample: one value per sample time, the last held to the end.
    held = control.simulate_closed_loop(heli, lq, man, T_FINAL, seed=7, wind=gust, accuracy="fast",
                                        wind_interpolation="hold")
    assert held.wind.shape == (3, held.t.size)
    assert np.array_equal(held.wind[:, :-1], gust.sample(times[:-1], np.random.default_rng(7)))
    assert np.array_equal(held.wind[:, -1], held.wind[:, -2])
    calm = control.simulate_closed_loop(heli, lq, man, T_FINAL, accuracy="fast")
    assert calm.wind is None and "wind" not in calm.to_xarray()


def test_dataframe_has_the_datasets_names_and_units(noisy):
    ds, df = noisy.to_xarray(), noisy.to_dataframe()
    assert df.index.name == "time" and np.array_equal(df.index.values, ds.time.values)
    for name in ("z", "theta0", "z_c", "e_z", "e_psi"):
        assert np.array_equal(df[name].values, ds[name].values), name
        assert df.attrs["units"][name] == ds[name].attrs["units"], name
    assert np.array_equal(df["saturated_theta1c"].values, ds.saturated.sel(input="theta1c").values)
    assert np.array_equal(df["wind_down"].values, ds.wind.sel(ned="down").values)
    assert df.attrs["units"]["wind_north"] == "m/s"
    assert df.attrs["title"] == ds.attrs["title"]


def test_open_loop_result_dataset(setup):
    heli = setup[0]
    tp = heli.trim(speed=3.0)
    r = smh.simulate(heli, tp.x, 0.5, tp.u, t_eval=np.linspace(0.0, 0.5, 11))
    ds = r.to_xarray()
    assert ds.sizes["time"] == 11 and ds.time.attrs["units"] == "s"
    for name, unit in zip(heli.state_names, heli.state_units):
        assert ds[name].dims == ("time",) and ds[name].attrs["units"] == unit
        assert ds[name].attrs["long_name"] == f"state {name}"
    for name in heli.input_names:
        assert ds[name].attrs == {"units": "rad", "long_name": f"command {name}"}
    assert bool(ds.success) and int(ds.steps) == r.stats["steps"]
    assert ds.attrs["title"] == "SimModHeli simulation" and ds.attrs["model"] == repr(heli)
    df = r.to_dataframe()
    assert list(df.columns[:heli.n_states]) == list(heli.state_names)
    assert np.array_equal(df["theta"].values, r["theta"])
    # A throttle model's throttle is a fraction, as in a sweep's Dataset.
    th = smh.Helicopter(rotor_speed="throttle")
    tpt = th.trim()
    rt = smh.simulate(th, tpt.x, 0.1, tpt.u, t_eval=[0.0, 0.1])
    assert rt.to_xarray().throttle.attrs["units"] == "1"
    assert sweep.grid(th, {"mass": [8.5]}, "trim").throttle.attrs["units"] == "1"


def test_generic_integration_result_has_no_invented_units():
    r = smh.integrate(lambda t, x: -x, [0.0, 0.5, 1.0], [1.0, 2.0])
    ds = r.to_xarray()
    assert "units" not in ds.x0.attrs and np.allclose(ds.x1, 2.0 * np.exp(-ds.time), rtol=1e-6)


@pytest.mark.parametrize("missing", ["xarray", "pandas"])
def test_missing_dependency_is_named(setup, noisy, monkeypatch, missing):
    if missing == "pandas":  # the Dataset made first (xarray needs pandas)
        ds = noisy.to_xarray()
        monkeypatch.setattr(type(noisy), "to_xarray", lambda self: ds)
    call = noisy.to_xarray if missing == "xarray" else noisy.to_dataframe
    monkeypatch.setitem(sys.modules, missing, None)  # `import missing` then raises ImportError
    with pytest.raises(ImportError, match=f"needs {missing}, a dependency of simmodheli.*pip install"):
        call()
    if missing == "xarray":  # the Monte Carlo and sweep Datasets say the same
        heli, lq, man, _ = setup
        with pytest.raises(ImportError, match="montecarlo.closed_loop needs xarray"):
            montecarlo.closed_loop(heli, lq, man, 1, executor="serial", progress=False)
        with pytest.raises(ImportError, match="sweep.grid needs xarray"):
            sweep.grid(heli, {"speed": [0.0]}, "trim")


def test_one_line_reprs(setup, noisy):
    heli, lq, man, _ = setup
    sched = control.design_scheduled(heli, [0.0, 2.0])
    lm = heli.linearize(heli.trim(speed=2.0))
    open_loop = smh.simulate(heli, heli.trim().x, 0.2, heli.trim().u)
    for obj in (noisy, noisy.index, lq, sched, lm, open_loop, open_loop.index):
        text = repr(obj)
        assert "\n" not in text and len(text) < 400, text
    assert repr(noisy).startswith("ClosedLoopResult(t = 0..1 s, 51 samples, 22 states; success; max |e|: z ")
    assert repr(lq).startswith("LQController(at 2 m/s, 50 Hz, 20 feedback states")
    assert repr(sched).startswith("ScheduledController(2 designs at 0..2 m/s, 50 Hz")
    assert repr(lm).startswith("LinearModel(18 states, 4 inputs, about {'speed': 2.0")
    batch_run = smh.batch.closed_loop(heli, lq, man, T_FINAL, n=2, accuracy="fast")
    trims = smh.batch.trim(heli, {"speed": [0.0, 2.0]}, jacobians=True)
    assert repr(batch_run) == "ClosedLoopBatch(2 cases, 51 sample times, 22 states kept; 2 succeeded)"
    assert repr(trims) == "TrimBatch(2 cases, 2 trimmed, with A and B)"
    with pytest.raises(AttributeError) as info:
        noisy.indx  # noqa: B018 - a typo
    assert len(str(info.value)) < 200


def test_trim_point_inputs_as_an_array(setup):
    heli = setup[0]
    tp = heli.trim(speed=2.0)
    assert tp.input_names == heli.input_names and tp.state_names == heli.state_names
    a = tp.inputs_array
    assert isinstance(a, np.ndarray) and a.shape == (heli.n_inputs,)
    assert [tp.inputs[k] for k in tp.input_names] == list(a)
    a[0] = 1.0  # a copy: the trim point is unchanged
    assert tp.u[0] == tp.inputs["theta0"] != 1.0


def test_a_single_run_dataset_round_trips_through_netcdf(noisy, tmp_path):
    """Every attribute is text or a number and every variable writable by scipy's NetCDF3
    writer, as for the Monte Carlo Dataset."""
    ds = noisy.to_xarray()
    ds.to_netcdf(tmp_path / "run.nc")
    with xr.open_dataset(tmp_path / "run.nc") as back:
        assert back.load().identical(ds)
