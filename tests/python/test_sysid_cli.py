"""simmodheli sweep and simmodheli identify: a virtual sweep written in the flight-record
schema with its figures, then identified back from those files; bad input is one line and
exit code 2, and nothing is left behind."""
import os
import re
import subprocess
import sys

import pytest

import simmodheli as smh
from simmodheli import sysid
from simmodheli.cli import main


def test_sweep_then_identify_writes_records_a_fitted_preset_and_a_report(tmp_path, capsys):
    sweeps = tmp_path / "sweeps"
    truth = tmp_path / "truth.toml"
    truth.write_text('base = "xtreme"\nIxx = 0.2\n')
    args = ["sweep", "--preset", str(truth), "--duration", "40", "--f-start", "0.2", "--f-stop", "6",
            "--seed", "3", "--out", str(sweeps)]
    for a in ("theta0", "theta1c", "theta1s", "theta0t"):
        args[1:1] = ["--axis", a]
    assert main(args) == 0
    names = sorted(p.name for p in sweeps.iterdir())
    for a in ("theta0", "theta1c", "theta1s", "theta0t"):
        assert f"sweep_{a}.csv" in names and f"sweep_{a}.png" in names
    assert "summary.md" in names and any(n.startswith("response_p_theta1c") for n in names)
    rec = sysid.FlightRecord.from_csv(sweeps / "sweep_theta1c.csv")
    assert rec.metadata["axis"] == ["theta1c"] and rec.metadata["input_hold_s"] == pytest.approx(0.02)

    fit = tmp_path / "fit"
    logs = [str(sweeps / f"sweep_{a}.csv") for a in ("theta0", "theta1c", "theta1s", "theta0t")]
    assert main(["identify", *logs, "--preset", "xtreme", "--free", "Ixx", "--out", str(fit)]) == 0
    out = capsys.readouterr().out
    assert "FitResult(frequency: Ixx=" in out
    files = sorted(p.name for p in fit.iterdir())
    assert "report.md" in files and "fitted.toml" in files and any(f.startswith("fit_0_p_theta1c") for f in files)
    fitted = smh.Parameters.from_toml(fit / "fitted.toml")
    assert fitted["Ixx"] == pytest.approx(0.2, rel=0.05)
    assert "| `Ixx` |" in (fit / "report.md").read_text()


def test_identify_bad_input_is_one_line_and_leaves_nothing(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("not a record\n")
    out = tmp_path / "fit"
    proc = subprocess.run([sys.executable, "-m", "simmodheli", "identify", str(bad), "--free", "Ixx",
                           "--out", str(out)], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert proc.returncode == 2
    assert "simmodheli flight record" in proc.stderr and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_sweep_refuses_bad_numbers(tmp_path, capsys):
    assert main(["sweep", "--axis", "theta1c", "--duration", "-5", "--out", str(tmp_path / "s")]) == 2
    assert "--duration -5" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


def test_identify_reads_dataflash_logs_through_a_mapping_file(tmp_path, capsys):
    """A virtual roll sweep of an airframe with Ixx = 0.2, written as an ArduPilot DataFlash
    log (servo PWM in whole microseconds), identified from the .bin through a mapping TOML:
    the fitted Ixx is the truth within its Cramer-Rao bound's two sigma."""
    from simmodheli.sysid import log_examples

    truth = tmp_path / "truth.toml"
    truth.write_text('base = "xtreme"\nIxx = 0.2\n')
    assert main(["sweep", "--preset", str(truth), "--axis", "theta1c", "--duration", "40", "--f-start", "0.2",
                 "--f-stop", "6", "--seed", "3", "--out", str(tmp_path / "sw")]) == 0
    rec = sysid.FlightRecord.from_csv(tmp_path / "sw" / "sweep_theta1c.csv")
    mapping = log_examples.example_mapping()
    mapping.to_toml(tmp_path / "mapping.toml")
    assert sysid.SwashplateMapping.from_toml(tmp_path / "mapping.toml") == mapping
    log = log_examples.write_example_dataflash(tmp_path / "flight.bin", mapping, record=rec)
    capsys.readouterr()
    assert main(["identify", str(log), "--mapping", str(tmp_path / "mapping.toml"), "--speed", "0",
                 "--input-hold", "0.02", "--free", "Ixx", "--out", str(tmp_path / "fit")]) == 0
    out = capsys.readouterr().out
    assert "FitResult(frequency: Ixx=" in out
    fitted = smh.Parameters.from_toml(tmp_path / "fit" / "fitted.toml")["Ixx"]
    sigma = float(re.search(r"Ixx=[\d.]+ \(([\d.]+) %\)", out).group(1)) / 100 * fitted
    assert abs(fitted - 0.2) < 2 * sigma

    # Without a mapping a log cannot give blade pitch; a CSV takes no mapping: one line, exit 2.
    assert main(["identify", str(log), "--free", "Ixx", "--out", str(tmp_path / "x")]) == 2
    assert "needs --mapping" in capsys.readouterr().err
    assert main(["identify", str(tmp_path / "sw" / "sweep_theta1c.csv"), "--mapping", str(tmp_path / "mapping.toml"),
                 "--free", "Ixx", "--out", str(tmp_path / "y")]) == 2
    assert "--mapping are for .bin and .ulg logs" in capsys.readouterr().err
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


@pytest.mark.parametrize("text, match", [
    ('type = "H3-120"\nchannels = [1, 2, 3]\ngains = [1e-3, 1e-3, 1e-3]\ncolour = "red"\n', "unknown key 'colour'"),
    ('type = "H3-120"\nchannels = [1, 2, 3]\n', "needs gains"),
    ('type = "H9"\nchannels = [1, 2, 3]\ngains = [1e-3, 1e-3, 1e-3]\n', "type = 'H9'"),
])
def test_a_bad_mapping_file_is_refused_by_name(tmp_path, text, match):
    bad = tmp_path / "m.toml"
    bad.write_text(text)
    with pytest.raises(ValueError, match=match):
        sysid.SwashplateMapping.from_toml(bad)
