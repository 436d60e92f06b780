"""Files read with a size cap; outputs of the command line that are whole or absent, and OS
errors found before the work.

Every file the package reads goes through :func:`read_capped` (bytes) or :func:`read_toml`
(a TOML table): a file larger than its cap (``/dev/zero``, a 50 MB log given by mistake) is
refused after reading cap + 1 bytes, and a TOML file nested deeper than
:data:`MAX_NESTING` levels is refused, each with a ValueError naming the file.

Every command that writes files does it through :func:`output_folder`::

    with output_folder(args.out, "reproduce") as out:   # checked now: one-line error, exit 2
        run(out.staging)                                  # write anything under out.staging
    print(out.report())                                   # "wrote 23 files to results: ..."

The files are written into a hidden staging folder inside the output folder and moved into
place (``os.replace``, atomic on one file system) only when the work has succeeded,
``summary.md`` (and any name in ``last``) after every other file; a failed or interrupted
run removes the staging folder and leaves the output folder as it was. :func:`run_command`
turns an OS error into one line on stderr and exit code 2, an interrupt into exit code 130,
each saying what was written.
"""
from __future__ import annotations

import contextlib
import csv
import os
import re
import shutil
import signal
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, Iterator, List, Sequence

from ._interrupts import EXIT_CODES, Received, command_signals, deferred, exit_code

try:
    import tomllib as _toml
except ModuleNotFoundError:  # Python < 3.11
    try:
        import tomli as _toml  # type: ignore[no-redef]
    except ModuleNotFoundError:  # pragma: no cover
        _toml = None  # type: ignore[assignment]

#: Deepest nesting of tables and arrays in a TOML file the package reads (its own files
#: need 4): deeper is refused before anything walks it recursively.
MAX_NESTING = 32


def read_capped(path, max_bytes: int, what: str) -> bytes:
    """The bytes of ``path``; ValueError "<path>: larger than <cap>, not a <what>" when it
    holds more than ``max_bytes`` (only cap + 1 bytes are read). An OSError (a missing
    file, a folder) is raised as it is: it names the file."""
    with open(path, "rb") as fh:
        raw = fh.read(max_bytes + 1)
    if len(raw) > max_bytes:
        size = f"{max_bytes // 1024} KiB" if max_bytes >= 1024 else f"{max_bytes} bytes"
        raise ValueError(f"{path}: larger than {size}, not {what}")
    return raw


def nesting(data: Any) -> int:
    """The depth of nested dicts and lists in ``data`` (iterative: no recursion limit)."""
    deepest, stack = 0, [(data, 1)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, (dict, list)):
            deepest = max(deepest, depth)
            if depth > MAX_NESTING:
                break
            stack.extend((v, depth + 1) for v in (value.values() if isinstance(value, dict) else value))
    return deepest


def read_toml(path, max_bytes: int, what: str) -> Dict[str, Any]:
    """The table of a TOML file read with :func:`read_capped`; every error a ValueError
    naming the file: not UTF-8, not TOML (a duplicate key named with its line), nested
    deeper than :data:`MAX_NESTING`."""
    if _toml is None:  # pragma: no cover
        raise RuntimeError("reading TOML needs Python >= 3.11 (tomllib) or the tomli package")
    raw = read_capped(path, max_bytes, what)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 text (byte {exc.start}: {raw[exc.start:exc.start + 1]!r})") from None
    try:
        data = _toml.loads(text)
    except _toml.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"at line (\d+)", msg)
        if m and ("overwrite" in msg or "declare" in msg):
            lines = text.splitlines()
            line = lines[int(m.group(1)) - 1] if int(m.group(1)) <= len(lines) else ""
            km = re.match(r"\s*\[*\s*[\"']?([^\"'=\]\s]+)", line)
            key = km.group(1) if km else "?"
            raise ValueError(f"{path}: duplicate key {key!r} at line {m.group(1)} ({msg})") from None
        raise ValueError(f"{path}: not valid TOML: {msg}") from None
    except RecursionError:
        raise ValueError(f"{path}: nested more than {MAX_NESTING} levels deep, not {what}") from None
    if nesting(data) > MAX_NESTING:
        raise ValueError(f"{path}: nested more than {MAX_NESTING} levels deep, not {what}")
    return data


class OutputFolder:
    """The output folder of one command run: ``staging`` to write into, ``written`` the
    files moved into ``path`` so far."""

    def __init__(self, path: Path, staging: Path) -> None:
        self.path = path
        self.staging = staging
        self.written: List[Path] = []

    def report(self) -> str:
        if not self.written:
            return f"wrote nothing to {self.path}"
        names = ", ".join(p.name for p in self.written)
        return f"wrote {len(self.written)} file{'s' if len(self.written) != 1 else ''} to {self.path}: {names}"


def check_folder(out, option: str = "--out") -> Path:
    """The output folder, created if needed and proven writable (a probe file written and
    removed) before any work; OSError or ValueError with a one-line message otherwise."""
    if out is None or str(out).strip() == "":
        raise ValueError(f"{option} '' is not a folder name")
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{option} {path} exists and is not a folder")
    path.mkdir(parents=True, exist_ok=True)
    fd, probe = tempfile.mkstemp(prefix=".simmodheli-probe-", dir=path)
    try:
        os.write(fd, b"probe\n")
        os.fsync(fd)
    finally:
        os.close(fd)
        os.unlink(probe)
    return path


def _missing_folders(path: Path) -> List[Path]:
    """The folders that ``path.mkdir(parents=True)`` would create, deepest first."""
    missing = []
    p = Path(os.path.abspath(path))
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    return missing


def _remove_if_empty(folders: Sequence[Path]) -> None:
    for d in folders:  # deepest first; stop at the first that holds something
        try:
            d.rmdir()
        except OSError:
            break


@contextlib.contextmanager
def output_folder(out, command: str, last: Sequence[str] = ("summary.md",)) -> Iterator[OutputFolder]:
    """Check ``out`` now, stage the run's files, and move them into place on success only
    (``last`` after the others; a Ctrl-C or SIGTERM during the move takes effect after
    it). On any exception (an interrupt included) the staging folder is removed, and so are
    the folders of ``out`` that this run created, if they are still empty."""
    created = _missing_folders(Path(out)) if out is not None and str(out).strip() else []
    try:
        path = check_folder(out)
        staging = Path(tempfile.mkdtemp(prefix=f".simmodheli-{command}-", dir=path))
    except BaseException:
        _remove_if_empty(created)
        raise
    folder = OutputFolder(path, staging)
    try:
        yield folder
        files = sorted(p for p in staging.rglob("*") if p.is_file())
        files.sort(key=lambda p: p.name in last)  # stable: the `last` names at the end
        with deferred():
            for src in files:
                dst = path / src.relative_to(staging)
                dst.parent.mkdir(parents=True, exist_ok=True)
                os.replace(src, dst)
                folder.written.append(dst)
            shutil.rmtree(staging, ignore_errors=True)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        if not folder.written:
            _remove_if_empty(created)
        raise


def os_error_text(exc: OSError) -> str:
    """One line for an OSError: "<file>: <reason>"."""
    reason = exc.strerror or str(exc)
    name = exc.filename if exc.filename is not None else ""
    return f"{name}: {reason}" if name else reason


def run_command(name: str, func: Callable[[], int], expected: tuple = (ValueError,),
                folder: Callable[[], "OutputFolder | None"] = lambda: None) -> int:
    """Run one command: bad input (``expected``) and OS errors are one line on stderr and
    exit code 2, Ctrl-C exit code 130 and SIGTERM 143 (the staging folder removed alike);
    each says what was written (``folder()``)."""
    received = Received()
    try:
        with command_signals() as received:
            return func()
    except KeyboardInterrupt as exc:
        return _interrupted(name, folder(), exit_code(exc))
    except Exception as exc:
        if received.signals:  # e.g. a C extension's ImportError for an interrupt in its initialisation
            return _interrupted(name, folder(), received.exit_code())
        f = folder()
        if isinstance(exc, OSError):
            print(f"simmodheli {name}: error: {os_error_text(exc)}; {f.report() if f else 'wrote nothing'}",
                  file=sys.stderr)
            return 2
        if isinstance(exc, expected):
            tail = f"; {f.report()}" if f else ""
            print(f"simmodheli {name}: error: {exc}{tail}", file=sys.stderr)
            return 2
        raise


def _interrupted(name: str, f: "OutputFolder | None", code: int) -> int:
    what = "terminated" if code == EXIT_CODES[signal.SIGTERM] else "interrupted"
    print(f"simmodheli {name}: {what}; {f.report() if f else 'wrote nothing'}", file=sys.stderr)
    return code


def new_file_mode() -> int:
    """The mode of an ordinary new file under this process's umask (0o666 less the umask)."""
    umask = os.umask(0o022)  # reading the umask sets it: restored at once
    os.umask(umask)
    return 0o666 & ~umask


def write_atomic(path, write: Callable[[Path], Any]) -> Path:
    """``write(tmp)`` into a hidden file beside ``path`` (same suffix), then moved into place
    (``os.replace``): ``path`` is whole or absent, the partial file removed on any failure.
    The file gets the mode of an ordinary new file (:func:`new_file_mode`): mkstemp alone
    would make it private (0600), unlike every other file the package writes."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, new_file_mode())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_text_atomic(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` whole or not at all (:func:`write_atomic`)."""
    return write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` whole or not at all (:func:`write_atomic`)."""
    return write_atomic(path, lambda tmp: tmp.write_bytes(data))


def csv_column(name: str, unit: str) -> str:
    """A CSV column name with its unit, ``name [unit]`` (the flight-record schema's; ``[-]``
    for a count or a flag): every CSV the package writes names its columns so."""
    return f"{name} [{unit}]"


def write_csv(path, header: Sequence[str], rows, float_format: str = "") -> Path:
    """A CSV file (:func:`write_atomic`): the header row, then ``rows``; floats written with
    ``float_format`` (e.g. ``".10g"``; empty: the shortest exact form)."""
    def write(tmp: Path) -> None:
        with tmp.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            for r in rows:
                w.writerow([format(v, float_format) if float_format and isinstance(v, float) else v for v in r])

    return write_atomic(path, write)
