"""The sources keep the project's style: the C++ passes clang-format (.clang-format), the
Python passes ruff ([tool.ruff] in pyproject.toml), over the files scripts/style_files.sh
lists (those scripts/format.sh formats). A failure names the first offending files; the
fix is `scripts/format.sh`."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TIMEOUT = 300  # s: both tools take seconds over the whole tree
SHOWN = 10  # offending files named in a failure


def _files(kind):
    out = subprocess.run(["bash", "-c", f". scripts/style_files.sh && style_{kind}_files"], cwd=ROOT,
                         capture_output=True, text=True, check=True, timeout=TIMEOUT).stdout.split()
    assert out, f"scripts/style_files.sh lists no {kind} files"
    return out


def _tool(name, env_var):
    """The tool: $CLANG_FORMAT / $RUFF, beside this Python (the venv's ruff), or on PATH."""
    found = os.environ.get(env_var) or shutil.which(name, path=str(Path(sys.executable).parent)) or shutil.which(name)
    if not found:
        pytest.fail(f"{name} not found: scripts/install.sh --test installs it (clang-format from Debian, "
                    f"ruff from the test extra)")
    return found


def _fail(what, offenders, detail):
    named = ", ".join(offenders[:SHOWN]) + (f" and {len(offenders) - SHOWN} more" if len(offenders) > SHOWN else "")
    pytest.fail(f"{what}: {len(offenders)} files need formatting: {named}; run scripts/format.sh\n{detail[:4000]}")


def test_cpp_is_clang_formatted():
    exe = _tool("clang-format", "CLANG_FORMAT")
    version = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=TIMEOUT).stdout
    r = subprocess.run([exe, "--style=file", "--dry-run", "-Werror", *_files("cpp")], cwd=ROOT,
                       capture_output=True, text=True, timeout=TIMEOUT)
    if r.returncode != 0:
        offenders = list(dict.fromkeys(re.findall(r"^(\S+?):\d+:\d+: error:", r.stderr, re.M)))
        if not offenders:  # not a formatting verdict: the tool itself failed
            pytest.fail(f"clang-format failed ({version.strip()}): {r.stderr[:4000]}")
        _fail(f"clang-format ({version.strip()})", offenders, r.stderr)


def test_python_passes_ruff():
    exe = _tool("ruff", "RUFF")
    r = subprocess.run([exe, "check", "--no-fix", "--output-format", "concise", *_files("python")], cwd=ROOT,
                       capture_output=True, text=True, timeout=TIMEOUT)
    if r.returncode != 0:
        offenders = list(dict.fromkeys(re.findall(r"^(\S+?\.py):\d+:\d+: ", r.stdout, re.M)))
        if not offenders:
            pytest.fail(f"ruff failed: {r.stdout[:2000]}{r.stderr[:2000]}")
        _fail("ruff check", offenders, r.stdout)
