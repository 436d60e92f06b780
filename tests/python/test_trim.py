"""Trim on helical trajectories (eqs. 25-28): equilibrium, kinematics, continuation, errors."""
import numpy as np
import pytest

import simmodheli as smh

OPTIONS = [("dynamic", "second_order"), ("dynamic", "none"), ("quasi_steady", "first_order"),
           ("quasi_steady", "none")]


@pytest.fixture(scope="module")
def heli():
    return smh.Helicopter()


def check_steady(heli, tp):
    """Every derivative vanishes but the position and heading rates, which follow the helix."""
    f = heli.derivatives(tp.x, tp.u)
    c = tp.condition
    idx = [i for i, n in enumerate(heli.state_names) if n not in ("psi", "x", "y", "z")]
    np.testing.assert_allclose(f[idx], 0.0, atol=1e-8)
    assert f[heli.state_index("psi")] == pytest.approx(c["turn_rate"], abs=1e-12)
    V, gam = c["speed"], c["flight_path_angle"]
    vel = f[[heli.state_index(n) for n in ("x", "y", "z")]]
    np.testing.assert_allclose(vel, [V * np.cos(gam), 0.0, -V * np.sin(gam)], atol=1e-10)  # eq. (28) at t = 0


@pytest.mark.parametrize("flapping,flybar", OPTIONS)
def test_hover_trim_is_an_equilibrium(flapping, flybar):
    h = smh.Helicopter(flapping=flapping, flybar=flybar)
    tp = h.trim(altitude=10.0)
    assert tp.residual_norm < 1e-8 and tp.iterations > 0
    check_steady(h, tp)
    assert tp["phi"] < 0  # the tail rotor side force is balanced by a roll to port (Fig. 8)


@pytest.mark.parametrize("cond", [
    dict(speed=8.0),
    dict(speed=5.0, flight_path_angle=0.1),
    dict(speed=5.0, flight_path_angle=-0.1),
    dict(speed=6.0, turn_rate=0.3),
    dict(speed=4.0, turn_rate=-0.2, flight_path_angle=0.05, altitude=500.0),
    dict(speed=3.0, sideslip=0.5),        # crabbing
    dict(speed=3.0, sideslip=np.pi / 2 - 0.2),  # nearly sideways
    dict(speed=0.0, turn_rate=0.5),       # hover turn
])
def test_helices(heli, cond):
    tp = heli.trim(**cond)
    check_steady(heli, tp)
    V = cond["speed"]
    if V > 0:
        v = tp.x[heli.state_index("v")]
        assert np.arcsin(v / V) == pytest.approx(cond.get("sideslip", 0.0), abs=1e-9)


def test_hover_trim_matches_the_test_fixture(hover):
    tp = hover.heli.trim(altitude=10.0)
    np.testing.assert_allclose(tp.u, hover.u, atol=1e-9)
    np.testing.assert_allclose(tp.x, hover.x, atol=1e-9)


def test_path_follows_the_simulation(heli):
    tp = heli.trim(speed=5.0, turn_rate=0.4, flight_path_angle=0.05, altitude=20.0)
    t = np.linspace(0.0, 0.5, 6)
    res = smh.simulate(heli, tp.x, 0.5, tp.u, t_eval=t, rtol=1e-10, atol=1e-12)
    pos = np.vstack([res["x"], res["y"], res["z"]])
    # The trim is unstable (hover phugoid), so only a short run stays on the helix.
    np.testing.assert_allclose(pos, tp.path(t), atol=1e-5)
    assert res["psi"][-1] == pytest.approx(tp["psi"] + 0.4 * 0.5, abs=1e-6)


def test_sweep_continuation_and_shape(heli):
    speeds = np.arange(0.0, 15.0)
    pts = heli.trim_sweep(speeds, progress=False)
    assert [p.condition["speed"] for p in pts] == list(speeds)
    theta0 = np.array([p["theta0"] for p in pts])
    pitch = np.array([p["theta"] for p in pts])
    # Fig. 6: the collective falls (induced power) then rises (fuselage drag); Fig. 8: the
    # nose pitches down more with speed.
    k = int(np.argmin(theta0))
    assert 0 < k < len(speeds) - 1
    assert np.all(np.diff(pitch) < 0)
    # Continuation: later points need few evaluations.
    assert max(p.function_evaluations for p in pts[1:]) <= 20


def test_failure_raises_trim_error_with_the_residuals(heli):
    with pytest.raises(smh.TrimError) as info:
        heli.trim(speed=5.0, max_evaluations=2)
    e = info.value
    assert isinstance(e, smh.SolverError)
    assert "too many function evaluations" in e.reason
    assert set(e.residuals) >= {"u_dot", "w_dot", "r_dot", "sideslip", "beta0_dot"}
    assert e.x.shape == (heli.n_states,) and e.u.shape == (4,)
    assert e.condition["speed"] == 5.0


@pytest.mark.parametrize("cond, needle", [
    (dict(speed=-1.0), "speed = -1"),
    (dict(flight_path_angle=2.0), "flight_path_angle = 2"),
    (dict(speed=1.0, sideslip=np.nan), "sideslip = nan"),
    (dict(altitude=20000.0), "altitude = 20000"),
])
def test_bad_conditions(heli, cond, needle):
    with pytest.raises(ValueError, match=needle):
        heli.trim(**cond)


def test_reproduce_command(tmp_path):
    """The main job writes every figure, its CSV and the summary table."""
    import subprocess
    import sys

    out = tmp_path / "res"
    proc = subprocess.run([sys.executable, "-m", "simmodheli", "reproduce", "--out", str(out)],
                          capture_output=True, text=True, check=True)
    assert "hover phugoid, flybarless" in proc.stdout
    for n in ("fig06_trim_collectives", "fig07_trim_cyclics", "fig08_trim_attitude", "fig09_eigenvalue_loci",
              "fig10_flybar_models", "fig11_partitions", "fig12_bar_parameters"):
        assert (out / f"{n}.png").stat().st_size > 1000
    trim = np.loadtxt(out / "fig06_08_trim.csv", delimiter=",", skiprows=1)
    assert trim.shape == (15, 7)
    text = (out / "summary.md").read_text()
    assert text.count("\n|") >= 15 and "Fig. 12" in text
    # Figs. 14-20 and the manoeuvres beyond the paper.
    for n in ("fig14_forward_velocity", "fig15_altitude", "fig16_collectives", "fig17_cyclics",
              "fig18_linear_velocities", "fig19_angular_velocities", "fig20_euler_angles", "fig21_speed_sweep",
              "fig22_coordinated_turn"):
        assert (out / f"{n}.png").stat().st_size > 1000
    man = np.loadtxt(out / "fig14_20_paper_maneuver.csv", delimiter=",", skiprows=1)
    assert man.shape == (601, 17)
    assert man[-1, 0] == pytest.approx(12.0)
    assert man[-1, 4] == pytest.approx(2.0, abs=0.02)  # altitude climbed 2 m
    assert "Closed loop: the paper's manoeuvre" in text and "collectives [deg] (Fig. 16)" in text
    assert "| Fig. 9: body modes" in text and "all found |" in text
    check_summary_markdown(text)  # valid Markdown: every row has its header's cells
    # the Fig. 9 cut-off is the same in the figure's data and in the summary
    from simmodheli.reproduce import FIG9_CUTOFF

    loci = np.loadtxt(out / "fig09_eigenvalue_loci.csv", delimiter=",", skiprows=1)
    assert np.all(np.hypot(loci[:, 1], loci[:, 2]) < FIG9_CUTOFF)
    assert f"abs(lambda) < {FIG9_CUTOFF:g} 1/s" in text
    assert "wrote " in proc.stdout and not list(out.glob(".simmodheli-*"))  # staging folder gone
    # One convention for every CSV (each column "name [unit]") and an ordinary file's mode.
    import os
    import re
    import stat

    for path in out.glob("*.csv"):
        head = path.read_text().splitlines()[0].split(",")
        assert all(re.fullmatch(r"[A-Za-z_][\w.]* \[[^\]]+\]", c) for c in head), (path.name, head)
    umask = os.umask(0o022)
    os.umask(umask)
    assert {stat.S_IMODE(p.stat().st_mode) for p in out.iterdir()} == {0o666 & ~umask}


def _markdown_tables(text):
    """Each table of a Markdown text, parsed by markdown-it (GFM tables): a list of
    (header cells, [row cells]) with every row checked against the raw line (a stray
    '|' inside a cell gives the line more cells than its header: markdown-it drops them)."""
    import re

    from markdown_it import MarkdownIt

    lines = text.splitlines()
    tokens = MarkdownIt("commonmark").enable("table").parse(text)
    tables, i = [], 0
    while i < len(tokens):
        if tokens[i].type == "table_open":
            start, end = tokens[i].map
            raw = [re.split(r"(?<!\\)\|", ln.strip().strip("|")) for ln in lines[start:end]]
            tables.append((raw[0], [r for k, r in enumerate(raw[1:]) if k != 0]))  # skip the |---| row
        i += 1
    return tables


def check_summary_markdown(text):
    tables = _markdown_tables(text)
    assert len(tables) >= 3  # the trim/stability table, the model options, the closed loop
    table_lines = sum(1 + 1 + len(rows) for _, rows in tables)
    assert table_lines == sum(1 for ln in text.splitlines() if ln.startswith("|")), \
        "a line starting with '|' is not inside a parsed table"
    for header, rows in tables:
        for row in rows:
            assert len(row) == len(header), f"{len(row)} cells under a {len(header)}-column header: {row}"
