"""The command line's conventions: every file a command writes has the mode of an ordinary
new file (the umask honoured: `montecarlo` wrote 0600 where `fly` wrote 0644), every CSV
names each column with its unit (``name [unit]``, the flight-record schema's), and --help
lists each command once."""
import csv
import os
import re
import stat

import pytest

from simmodheli import _io, cli
from simmodheli.cli import commands as cli_commands

UNIT_COLUMN = re.compile(r"^[A-Za-z_][\w.]* \[[^\]]+\]$")


def header(path):
    with path.open(newline="") as fh:
        return next(csv.reader(fh))


def modes(folder):
    return {p.name: stat.S_IMODE(p.stat().st_mode) for p in folder.rglob("*") if p.is_file()}


@pytest.fixture
def umask_027():
    old = os.umask(0o027)
    try:
        yield 0o640
    finally:
        os.umask(old)


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_write_atomic_honours_the_umask(tmp_path, umask):
    old = os.umask(umask)
    try:
        path = _io.write_atomic(tmp_path / "f.nc", lambda tmp: tmp.write_text("x"))
        text = _io.write_text_atomic(tmp_path / "g.txt", "y")
        table = _io.write_csv(tmp_path / "h.csv", ["a [m]"], [[1.5]])
    finally:
        os.umask(old)
    for p in (path, text, table):
        assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~umask, p.name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.nc", "g.txt", "h.csv"]  # no partial file left


def test_write_atomic_leaves_nothing_on_failure(tmp_path):
    def fails(tmp):
        tmp.write_text("half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space"):
        _io.write_atomic(tmp_path / "x.csv", fails)
    assert list(tmp_path.iterdir()) == []


def test_commands_write_ordinary_modes_and_unit_columns(tmp_path, umask_027, capsys):
    assert cli.main(["demo", "--t-final", "0.5", "--out", str(tmp_path / "demo")]) == 0
    assert cli.main(["fly", "--accuracy", "fast", "--out", str(tmp_path / "fly")]) == 0
    assert cli.main(["montecarlo", "--n", "3", "--seed", "4", "--accuracy", "fast",
                     "--out", str(tmp_path / "mc")]) == 0
    capsys.readouterr()
    for sub in ("demo", "fly", "mc"):
        found = modes(tmp_path / sub)
        assert found and set(found.values()) == {umask_027}, (sub, {k: oct(v) for k, v in found.items()})
    csvs = sorted(tmp_path.rglob("*.csv"))
    assert [p.name for p in csvs] == ["rigid_body_tumble.csv", "fly_paper.csv", "montecarlo_metrics.csv"]
    for path in csvs:
        bad = [c for c in header(path) if not UNIT_COLUMN.match(c)]
        assert not bad, (path.name, bad)
    # The units are the data's: degrees where fly's CSV shows degrees, SI in the metrics.
    fly, metrics = header(csvs[1]), header(csvs[2])
    assert fly[0] == "t [s]" and "theta0 [deg]" in fly and "p [rad/s]" in fly and "altitude [m]" in fly
    assert {"max_abs_error_z [m]", "rms_error_psi [rad]", "max_abs_error_u [m/s]", "mass [kg]"} <= set(metrics)
    assert header(csvs[0])[:4] == ["t [s]", "u [m/s]", "v [m/s]", "w [m/s]"]


def test_help_lists_each_command_once():
    top = cli.build_parser().format_help()
    names = list(cli_commands.command_lines())
    assert names == ["reproduce", "fly", "demo", "fmu", "montecarlo", "sweep", "identify"]
    for name in names:
        lines = [line for line in top.splitlines() if line.split()[:1] == [name]]
        assert len(lines) == 1, (name, lines)


def test_the_command_envelope_shows_the_spread_across_airframes_not_the_noise():
    """Each flight's command is its airframe's (a constant offset here) plus the controller's
    per-sample reaction to the sensor noise: the envelope's band is the offsets' spread,
    where the band of the raw samples would be three times wider, the same in every flight."""
    import numpy as np
    import xarray as xr

    from simmodheli.cli.montecarlo import command_envelope

    rng = np.random.default_rng(7)
    n, t = 400, np.arange(0.0, 10.0, 0.02)
    offsets = rng.normal(0.0, 0.01, n)
    raw = offsets[:, None] + rng.normal(0.0, 0.03, (n, t.size))
    ds = xr.Dataset({"theta0": (("case", "time"), raw), "success": ("case", np.ones(n, bool))},
                    coords={"case": np.arange(n), "time": t})
    q = command_envelope(ds, "theta0")
    spread = np.quantile(offsets, 0.95) - np.quantile(offsets, 0.05)
    inner = slice(50, -50)  # away from the window's ends
    width = q[2, inner] - q[0, inner]
    assert np.all(np.abs(width / spread - 1) < 0.25), (width.min() / spread, width.max() / spread)
    raw_width = np.quantile(raw, 0.95, axis=0) - np.quantile(raw, 0.05, axis=0)
    assert raw_width[inner].min() > 2.5 * spread
    np.testing.assert_allclose(q[1, inner], np.median(offsets), atol=0.3 * spread)
