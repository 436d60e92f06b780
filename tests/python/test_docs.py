"""The documentation site builds without a warning: Sphinx with MyST over docs/*.md and
the API reference from the docstrings (sphinx-build -W, as for a release)."""
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"


@pytest.mark.full  # not in `scripts/test.sh --quick`
def test_sphinx_build_without_warnings(tmp_path):
    # sphinx and myst-parser: the [docs] extra, which the test extra installs
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                           "-d", str(tmp_path / "doctrees"), str(DOCS), str(tmp_path / "html")],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"sphinx-build -W failed:\n{proc.stdout}\n{proc.stderr}"
    html = (tmp_path / "html")
    for page in ("index", "model", "robustness", "control", "api/index"):
        assert (html / f"{page}.html").is_file(), page
    assert "simmodheli.simulate" in (html / "api" / "index.html").read_text()
