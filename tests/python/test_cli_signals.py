"""The command line answers Ctrl-C (SIGINT) and SIGTERM alike: while it loads, exit 130 or
143 with one line and no traceback; while it works, the staging folder is removed, and so
is an --out folder the run created; after the command, a signal during the interpreter's
shutdown still exits 130. Each runs the real command in a subprocess."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from simmodheli import _interrupts
from simmodheli._io import output_folder


# Sends a signal to its own process when a given module starts to import (deterministic:
# no sleeping for a guessed time).
SITECUSTOMIZE = '''
import os, signal, sys
_at, _sig = os.environ.get("SIGNAL_AT_IMPORT"), getattr(signal, os.environ.get("SIGNAL_NAME", "SIGINT"))
class _Hook:
    def find_spec(self, name, path=None, target=None):
        if name == _at:
            sys.meta_path.remove(self)
            os.kill(os.getpid(), _sig)
        return None
if _at:
    sys.meta_path.insert(0, _Hook())
'''


def _env(tmp_path, **extra):
    hooks = tmp_path / "hooks"
    hooks.mkdir(exist_ok=True)
    (hooks / "sitecustomize.py").write_text(SITECUSTOMIZE)
    env = dict(os.environ)
    # the hooks first; the package is the installed one, as every test's (the source tree has no
    # compiled core)
    env["PYTHONPATH"] = os.pathsep.join([str(hooks), env.get("PYTHONPATH", "")])
    env.update(extra)
    return env


def _launchers():
    out = [[sys.executable, "-m", "simmodheli"]]
    script = Path(sys.executable).parent / "simmodheli"
    if script.exists():  # the console script of the installed package (imports from PYTHONPATH first)
        out.append([str(script)])
    return out


@pytest.mark.parametrize("launcher", _launchers(), ids=lambda a: "script" if len(a) == 1 else "-m")
@pytest.mark.parametrize("module", ["numpy", "simmodheli._core", "simmodheli.control",
                                    "simmodheli.cli.montecarlo"])
@pytest.mark.parametrize("name,code", [("SIGINT", 130), ("SIGTERM", 143)])
def test_a_signal_while_loading_is_quiet(tmp_path, launcher, module, name, code):
    out = tmp_path / "out"
    r = subprocess.run(launcher + ["demo", "--t-final", "0.5", "--out", str(out)], capture_output=True, text=True,
                       timeout=120, env=_env(tmp_path, SIGNAL_AT_IMPORT=module, SIGNAL_NAME=name))
    assert r.returncode == code, r.stderr
    assert "Traceback" not in r.stderr and r.stderr.strip() == "simmodheli: interrupted while starting; wrote nothing"
    assert not out.exists()


def test_importing_the_package_keeps_the_handlers(tmp_path):
    # Only the command line changes how signals are handled; a program importing the package
    # keeps Python's KeyboardInterrupt.
    # (compared with the handlers the interpreter started with: a process started in the
    # background of a non-interactive shell inherits SIGINT ignored, and Python keeps that)
    code = ("import signal; before = (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)); "
            "import simmodheli, simmodheli.cli; "
            "assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before; print('ok')")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=_env(tmp_path))
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


def _signal_once_staging(tmp_path, out: Path, sig):
    """Run `reproduce`, send ``sig`` once its staging folder exists; (process, stderr)."""
    proc = subprocess.Popen([sys.executable, "-m", "simmodheli", "reproduce", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(tmp_path))
    try:
        deadline = time.monotonic() + 300
        while not (out.is_dir() and any(p.name.startswith(".simmodheli-reproduce-") for p in out.iterdir())):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no staging folder appeared"
            time.sleep(0.01)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc, err


@pytest.mark.parametrize("sig,code,word", [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "interrupted")])
def test_a_signal_during_the_work_leaves_nothing(tmp_path, sig, code, word):
    out = tmp_path / "new" / "results"  # neither folder exists: the run creates both
    proc, err = _signal_once_staging(tmp_path, out, sig)
    assert proc.returncode == code, err
    assert "Traceback" not in err and f"simmodheli reproduce: {word}; wrote nothing to {out}" in err, err
    assert not (tmp_path / "new").exists()  # the folders it created, removed again


def test_a_signal_during_the_work_keeps_an_existing_folder(tmp_path):
    out = tmp_path / "results"
    out.mkdir()
    (out / "mine.txt").write_text("x")
    proc, err = _signal_once_staging(tmp_path, out, signal.SIGTERM)
    assert proc.returncode == 143, err
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt"]


def test_a_signal_during_shutdown_exits_130(tmp_path):
    # The command has ended (files written, report printed); a Ctrl-C while the interpreter
    # shuts down (here from an atexit hook) must not turn into exit code 0.
    out = tmp_path / "out"
    code = ("import atexit, os, signal, sys; sys.argv[0] = 'simmodheli'; "
            "from simmodheli.cli import main; "
            "atexit.register(lambda: (os.kill(os.getpid(), signal.SIGINT), __import__('time').sleep(5))); "
            f"sys.exit(main(['demo', '--t-final', '0.5', '--out', {str(out)!r}]))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=_env(tmp_path))
    assert r.returncode == 130, (r.stdout, r.stderr)
    assert "wrote 2 files" in r.stdout and "Traceback" not in r.stderr
    assert "simmodheli: interrupted after the command ended" in r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["rigid_body_tumble.csv", "summary.md"]


def test_a_signal_while_moving_the_files_waits_for_the_move(tmp_path, monkeypatch):
    # Python's own ^C handler, whatever this process inherited (SIGINT is ignored in a process
    # started in the background of a non-interactive shell, as a CI runner may start pytest)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _signal_while_moving(tmp_path, monkeypatch)
    finally:
        signal.signal(signal.SIGINT, previous)


def _signal_while_moving(tmp_path, monkeypatch):
    real = os.replace

    def replace_then_interrupt(src, dst):
        real(src, dst)
        signal.raise_signal(signal.SIGINT)  # ^C after each file is moved into place

    with pytest.raises(KeyboardInterrupt):
        with output_folder(tmp_path / "out", "t") as f:
            for name in ("a.csv", "b.csv", "summary.md"):
                (f.staging / name).write_text(name)
            monkeypatch.setattr(os, "replace", replace_then_interrupt)
    assert [p.name for p in f.written] == ["a.csv", "b.csv", "summary.md"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["a.csv", "b.csv", "summary.md"]


def test_running_as_cli(monkeypatch):
    monkeypatch.setattr(sys, "argv", ["/venv/bin/simmodheli", "demo"])
    assert _interrupts.running_as_cli()
    monkeypatch.setattr(sys, "argv", ["-m", "demo"])
    monkeypatch.setattr(sys, "orig_argv", ["python", "-X", "importtime", "-m", "simmodheli", "demo"], raising=False)
    assert _interrupts.running_as_cli()
    monkeypatch.setattr(sys, "orig_argv", ["python", "-m", "pytest"], raising=False)
    assert not _interrupts.running_as_cli()
    monkeypatch.setattr(sys, "argv", ["/some/script.py"])
    assert not _interrupts.running_as_cli()
