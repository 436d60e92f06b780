"""The generated closed forms are fresh: tools/derive_main_rotor.py, run with the sympy
version pinned in pyproject.toml's test extra, regenerates both headers (the model's hub-axes
and flybar forms, and the wind-axes forms only the tests use) into a temporary folder, and
they equal the committed ones byte for byte; their banners record that sympy version."""
import difflib
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "derive_main_rotor.py"
HEADERS = ("cpp/include/simmodheli/components/detail/main_rotor_closed_form.hpp",
           "bindings/main_rotor_closed_form_wind.hpp")
TIMEOUT = 600  # s: the derivation takes 15 s unloaded
MAX_BYTES = 1 << 20  # each header is ~50 kB
REGENERATE = "python tools/derive_main_rotor.py"


def _read(path: Path) -> str:
    with open(path, "rb") as f:
        return f.read(MAX_BYTES).decode("utf-8")


def _pinned_sympy():
    """The test extra's sympy==X, found as the tool finds it (its pinned_sympy)."""
    pins = re.findall(r'"sympy==([^"]+)"', _read(ROOT / "pyproject.toml"))
    assert len(pins) == 1, f"pyproject.toml: expected one sympy==X pin in the test extra, found {pins}"
    return pins[0]


def test_banners_record_the_pinned_sympy():
    pin = _pinned_sympy()
    for rel in HEADERS:
        banner = _read(ROOT / rel).splitlines()[1]
        assert f"with sympy {pin} --" in banner, (f"{rel}: the banner {banner!r} does not record sympy {pin} "
                                                  f"(pyproject.toml's pin); regenerate with {REGENERATE}")


def test_headers_regenerate_identically(tmp_path):
    pin = _pinned_sympy()
    probe = subprocess.run([sys.executable, "-c", "import sympy; print(sympy.__version__)"],
                           capture_output=True, text=True, timeout=TIMEOUT)
    installed = probe.stdout.strip()
    assert probe.returncode == 0 and installed == pin, (
        f"sympy {installed or 'is not installed'} beside {sys.executable}, pyproject.toml pins {pin}: "
        f"scripts/install.sh --test installs the test extra")
    r = subprocess.run([sys.executable, str(TOOL), "--root", str(tmp_path)], cwd=ROOT,
                       capture_output=True, text=True, timeout=TIMEOUT)
    assert r.returncode == 0, f"{TOOL.name} failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    stale = []
    for rel in HEADERS:
        want, have = _read(tmp_path / rel), _read(ROOT / rel)
        if want != have:
            diff = "".join(list(difflib.unified_diff(have.splitlines(True), want.splitlines(True),
                                                     f"{rel} (committed)", f"{rel} (regenerated)"))[:40])
            stale.append(f"{rel}:\n{diff}")
    if stale:
        pytest.fail(f"{len(stale)} generated header(s) differ from what tools/derive_main_rotor.py derives; "
                    f"regenerate with {REGENERATE} (sympy {pin}) and commit:\n" + "\n".join(stale))
