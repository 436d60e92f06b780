"""Issue 13, command line: one-line errors with exit code 2 found before the work,
outputs whole or absent, --preset as a TOML path, validated options, help everywhere."""
import argparse
import errno

import pytest

from simmodheli import cli
from simmodheli.cli import demo as demo_command
from simmodheli._io import output_folder


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(capsys, *argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2, (code, out, err)
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert needle in err, err
    return err


def test_bad_output_folders(capsys, tmp_path):
    one_line_error(capsys, "demo", "--out", "", needle="--out '' is not a folder name")
    f = tmp_path / "a_file"
    f.write_text("x")
    one_line_error(capsys, "demo", "--out", str(f), needle="exists and is not a folder")
    one_line_error(capsys, "demo", "--out", "/proc/simmodheli/out", needle="/proc/simmodheli")
    one_line_error(capsys, "reproduce", "--out", str(f / "sub"), needle="Not a directory")


@pytest.mark.parametrize("t_final", ["-1", "0", "inf", "1e7", "nan"])
def test_demo_t_final_validated(capsys, tmp_path, t_final):
    one_line_error(capsys, "demo", "--t-final", t_final, "--out", str(tmp_path), needle="--t-final")
    assert list(tmp_path.iterdir()) == []


def test_demo_writes_its_own_folder(capsys, tmp_path, monkeypatch):
    assert cli.build_parser().parse_args(["demo"]).out == "results/demo"
    code, out, err = run(capsys, "demo", "--t-final", "0.5", "--out", str(tmp_path))
    assert code == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rigid_body_tumble.csv", "summary.md"]
    assert "wrote 2 files to" in out


def test_a_failed_run_leaves_nothing_and_says_so(capsys, tmp_path, monkeypatch):
    def full_disk(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device", "rigid_body_tumble.csv")

    monkeypatch.setattr(demo_command, "write_csv", full_disk)
    err = one_line_error(capsys, "demo", "--t-final", "0.5", "--out", str(tmp_path), needle="No space left on device")
    assert "wrote nothing" in err
    assert list(tmp_path.iterdir()) == []  # no half-written file, no staging folder


def test_an_interrupted_run_leaves_nothing_and_says_so(capsys, tmp_path, monkeypatch):
    real = demo_command.write_csv

    def interrupted(path, *a, **k):
        real(path, *a, **k)  # one file written into the staging folder, then ^C
        raise KeyboardInterrupt

    monkeypatch.setattr(demo_command, "write_csv", interrupted)
    code, out, err = run(capsys, "demo", "--t-final", "0.5", "--out", str(tmp_path))
    assert code == 130 and "interrupted; wrote nothing" in err
    assert list(tmp_path.iterdir()) == []
    created = tmp_path / "new" / "out"  # a folder the run created is removed again
    code, out, err = run(capsys, "demo", "--t-final", "0.5", "--out", str(created))
    assert code == 130 and not (tmp_path / "new").exists()


def test_summary_is_moved_last(tmp_path):
    with output_folder(tmp_path, "t") as f:
        for name in ("summary.md", "b.csv", "a.png"):
            (f.staging / name).write_text(name)
    assert [p.name for p in f.written] == ["a.png", "b.csv", "summary.md"]


@pytest.mark.parametrize("limits,needle", [(["100"], "--limit-deg 100: each actuator limit must lie in (0, 90) deg"),
                                           (["-2"], "--limit-deg -2"),
                                           (["5", "5"], "expected 1 or 4 values [deg], got 2")])
def test_fly_limit_errors_in_degrees(capsys, tmp_path, limits, needle):
    one_line_error(capsys, "fly", "--limit-deg", *limits, "--out", str(tmp_path), needle=needle)


def test_fly_seed_needs_gusts_and_presets_are_checked(capsys, tmp_path):
    one_line_error(capsys, "fly", "--seed", "3", "--out", str(tmp_path), needle="--seed seeds the turbulence")
    one_line_error(capsys, "fly", "--preset", "nosuch", "--out", str(tmp_path), needle="neither a preset")
    one_line_error(capsys, "fly", "--preset", str(tmp_path / "missing.toml"), "--out", str(tmp_path),
                   needle="no such file")
    one_line_error(capsys, "reproduce", "--preset", "nosuch", "--out", str(tmp_path), needle="neither a preset")


def test_fly_with_a_partial_toml_preset(capsys, tmp_path):
    preset = tmp_path / "heavy.toml"
    preset.write_text('base = "xtreme"\nmass = 8.7\n')
    out = tmp_path / "out"
    code, text, err = run(capsys, "fly", "--preset", str(preset), "--accuracy", "fast", "--out", str(out))
    assert code == 0, err
    assert sorted(p.name for p in out.iterdir()) == ["fly_paper.csv", "fly_paper.png"]
    assert f"preset {preset}" in text


def _subparsers(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action
    raise AssertionError("no subcommands")


def test_help_everywhere_and_no_rst():
    parser = cli.build_parser()
    top = parser.format_help()
    sub = _subparsers(parser)
    for name in sub.choices:
        assert name in top
    assert "``" not in top and ":func:" not in top
    listed = top[top.index("Commands:"):]
    for name in sub.choices:  # the epilog's list of commands names every command
        assert f"\n  {name} " in listed, name
    for name, p in sub.choices.items():
        text = p.format_help()
        assert "``" not in text and ":func:" not in text, name
        for action in p._actions:
            assert action.help and action.help != argparse.SUPPRESS, (name, action.dest)


def test_fmu_output_is_checked_before_the_work(capsys, tmp_path, monkeypatch):
    from simmodheli.interop import fmu

    def no_work(*a, **k):
        raise AssertionError("the FMU was built before --out was checked")

    monkeypatch.setattr(fmu, "build_fmu", no_work)
    one_line_error(capsys, "fmu", "--out", str(tmp_path / "heli.zip"), needle="must end in .fmu")
    one_line_error(capsys, "fmu", "--out", "/proc/simmodheli/heli.fmu", needle="/proc/simmodheli")
    (tmp_path / "d.fmu").mkdir()
    one_line_error(capsys, "fmu", "--out", str(tmp_path / "d.fmu"), needle="is a folder")
    one_line_error(capsys, "fmu", "--preset", str(tmp_path / "none.toml"), "--out", str(tmp_path / "h.fmu"),
                   needle="no such file")


def test_montecarlo_errors_before_the_work_and_nothing_half_written(capsys, tmp_path, monkeypatch):
    from simmodheli import montecarlo

    def no_work(*a, **k):
        raise AssertionError("the flights started before the options were checked")

    monkeypatch.setattr(montecarlo, "closed_loop", no_work)
    out = tmp_path / "mc"
    one_line_error(capsys, "montecarlo", "--n", "2", "--out", "/proc/simmodheli/mc", needle="/proc/simmodheli")
    one_line_error(capsys, "montecarlo", "--n", "2", "--wind-20ft", "-1", "--out", str(out), needle="--wind-20ft -1")
    one_line_error(capsys, "montecarlo", "--n", "2", "--threads", "0", "--out", str(out), needle="--threads 0")
    one_line_error(capsys, "montecarlo", "--n", "2", "--uncertainty", str(tmp_path / "none.toml"), "--out", str(out),
                   needle="--uncertainty")
    one_line_error(capsys, "montecarlo", "--n", "2", "--preset", "nosuch", "--out", str(out), needle="nosuch")

    def fails(*a, **k):
        raise ValueError("a flight could not start")

    monkeypatch.setattr(montecarlo, "closed_loop", fails)
    err = one_line_error(capsys, "montecarlo", "--n", "2", "--out", str(out), needle="a flight could not start")
    assert "wrote nothing" in err and not out.exists()  # no staging folder, no half file, no folder it made
