"""Every file the package reads has a size cap and a nesting limit: /dev/zero, a file larger
than the cap and a file nested 100,000 levels deep are each one ValueError naming the file
(never a MemoryError, a RecursionError or a process that grows until it is killed)."""
import os
import subprocess
import sys

import pytest

import simmodheli as s
from simmodheli import _io, mass_properties
from simmodheli.cli import montecarlo as montecarlo_cli
from simmodheli.sysid import FlightRecord



def _limited_env():
    env = dict(os.environ)
    return env  # the installed package, as every test's


def _limit_memory():  # run in the child: 3 GiB of address space, so a runaway read fails fast
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))


def test_montecarlo_uncertainty_dev_zero_is_one_line(tmp_path):
    out = tmp_path / "mc"
    r = subprocess.run([sys.executable, "-m", "simmodheli", "montecarlo", "--n", "1", "--out", str(out),
                        "--uncertainty", "/dev/zero"], capture_output=True, text=True, timeout=300,
                       env=_limited_env(), preexec_fn=_limit_memory)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "--uncertainty /dev/zero: larger than 1024 KiB, not an uncertainty file" in lines[0]
    assert not out.exists()  # refused before the output folder is made


def _deep_toml(depth):
    return "mass = " + "[" * depth + "]" * depth + "\n"


@pytest.mark.parametrize("depth", [_io.MAX_NESTING + 1, 100_000])
def test_uncertainty_file_nested_too_deeply(tmp_path, depth):
    path = tmp_path / "u.toml"
    path.write_text(_deep_toml(depth))
    with pytest.raises(ValueError, match=f"--uncertainty {path}: nested more than {_io.MAX_NESTING} levels"):
        montecarlo_cli._uncertainty(str(path))


def test_uncertainty_file_too_large(tmp_path):
    path = tmp_path / "u.toml"
    path.write_text("# " + "x" * (montecarlo_cli.MAX_UNCERTAINTY_BYTES + 1) + "\n")
    with pytest.raises(ValueError, match="larger than 1024 KiB"):
        montecarlo_cli._uncertainty(str(path))


def test_uncertainty_file_is_read(tmp_path):
    path = tmp_path / "u.toml"
    path.write_text('mass = { dist = "normal", std = 0.05, relative = true }\n')
    assert montecarlo_cli._uncertainty(str(path)) == {"mass": {"dist": "normal", "std": 0.05, "relative": True}}


@pytest.mark.parametrize("depth", [_io.MAX_NESTING + 1, 100_000])
def test_component_file_nested_too_deeply(tmp_path, depth):
    path = tmp_path / "c.toml"
    path.write_text(_deep_toml(depth))
    with pytest.raises(ValueError, match=f"{path}: nested more than"):
        mass_properties.load_components(path)


def test_component_file_too_large(tmp_path):
    path = tmp_path / "c.toml"
    path.write_bytes(b"#" * (mass_properties.MAX_COMPONENT_BYTES + 1))
    with pytest.raises(ValueError, match=f"{path}: larger than 1024 KiB, not a component file"):
        mass_properties.load_components(path)


def test_parameter_file_nested_within_the_recursion_limit(tmp_path):
    # 500 levels parse without a RecursionError; the nesting limit still refuses them.
    path = tmp_path / "p.toml"
    path.write_text('base = "xtreme"\n' + _deep_toml(500))
    with pytest.raises(ValueError, match=f"{path}: nested more than {_io.MAX_NESTING} levels"):
        s.Parameters.from_toml(path)


def test_read_capped_counts_bytes(tmp_path):
    path = tmp_path / "f"
    path.write_bytes(b"x" * 10)
    assert _io.read_capped(path, 10, "a probe") == b"x" * 10
    with pytest.raises(ValueError, match="larger than 9 bytes, not a probe"):
        _io.read_capped(path, 9, "a probe")
    with pytest.raises(ValueError, match="/dev/zero: larger than 64 KiB"):
        _io.read_capped("/dev/zero", 64 << 10, "a probe")


def test_nesting_is_iterative():
    deep = []
    for _ in range(100_000):
        deep = [deep]
    assert _io.nesting(deep) == _io.MAX_NESTING + 1  # stops counting past the limit
    assert _io.nesting({"a": [1, {"b": [2]}]}) == 4
    assert _io.nesting(3) == 0


def test_flight_record_metadata_nested_too_deeply(tmp_path):
    path = tmp_path / "r.csv"
    for depth in (_io.MAX_NESTING + 1, 100_000):
        path.write_text("# simmodheli flight record 1\n# metadata: " + "[" * depth + "]" * depth
                        + "\nt [s]\n0.0\n")
        with pytest.raises(ValueError, match=f"{path}, line 2: the metadata is nested more than"):
            FlightRecord.from_csv(path)


def test_controller_file_is_read_with_a_cap():
    # The C++ reader (load_dcontroller) reads whole lines: /dev/zero has none and grew without end.
    from simmodheli import control

    with pytest.raises(ValueError, match=r"load_dcontroller: /dev/zero is larger than 16777216 bytes, "
                                         r"not a controller file"):
        control.load_core("/dev/zero")
