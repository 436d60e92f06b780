"""Issue 13, TOML: every error names the file; a size cap; duplicate keys named; types
checked; a partial file over a preset with ``base = "xtreme"``."""
import pytest

import simmodheli as s
from simmodheli.parameters import MAX_TOML_BYTES


def write(tmp_path, text, name="p.toml", mode="w"):
    path = tmp_path / name
    if mode == "wb":
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def refused(path, needle):
    with pytest.raises(ValueError) as e:
        s.Parameters.from_toml(path)
    msg = str(e.value)
    assert str(path) in msg, msg
    assert needle in msg, msg
    return msg


def test_encoding_error_names_the_file(tmp_path):
    refused(write(tmp_path, b'base = "xtreme"\nmass = 9.0 # \xff\xfe\n', mode="wb"), "not UTF-8 text")


def test_deep_nesting_names_the_file(tmp_path):
    refused(write(tmp_path, "mass = " + "[" * 100_000 + "]" * 100_000 + "\n"), "p.toml")


def test_size_cap(tmp_path):
    path = write(tmp_path, "# " + "x" * (MAX_TOML_BYTES + 10) + "\n")
    refused(path, "larger than 1024 KiB")
    with pytest.raises(ValueError, match="/dev/zero: larger than"):
        s.Parameters.from_toml("/dev/zero")


def test_duplicate_key_is_named(tmp_path):
    refused(write(tmp_path, 'base = "xtreme"\nmass = 9.0\nIxx = 0.2\nmass = 9.5\n'), "duplicate key 'mass' at line 4")


def test_types(tmp_path):
    refused(write(tmp_path, 'base = "xtreme"\nmr_blades = 2.0\n'), "mr_blades = 2.0 is invalid: must be an integer")
    refused(write(tmp_path, 'base = "xtreme"\nmr_blades = "2"\n'), "mr_blades = '2' is invalid")
    refused(write(tmp_path, 'base = "xtreme"\nmass = { value = 9.0, note = 3 }\n'), "note = 3 must be a string")
    refused(write(tmp_path, 'base = "xtreme"\nmass = { value = 9.0, unit = 1 }\n'), "unit = 1 must be a string")
    refused(write(tmp_path, "base = 3\n"), "base = 3 must be a preset name")
    refused(write(tmp_path, 'base = "nosuch"\n'), "is neither a preset")
    refused(write(tmp_path, 'base = "xtreme"\nmass = 1e300\n'), "physical range (0.0, 500.0] kg")


def test_partial_file_over_a_preset(tmp_path):
    path = write(tmp_path, 'base = "xtreme"\nmass = 9.0\nmr_omega = { value = 150.0, note = "slowed down" }\n')
    p = s.Parameters.from_toml(path)
    x = s.load_preset("xtreme")
    assert p == x.replace(mass=9.0, mr_omega=150.0)
    assert p.notes["mr_omega"] == "slowed down" and p.notes["Ixx"] == x.notes["Ixx"] and "mass" not in p.notes
    # a file over that file (relative path), and the base's own errors named
    child = write(tmp_path, 'base = "p.toml"\nmass = 9.5\n', name="child.toml")
    assert s.Parameters.from_toml(child) == p.replace(mass=9.5)
    loop = write(tmp_path, 'base = "loop.toml"\n', name="loop.toml")
    refused(loop, "levels of base files")
