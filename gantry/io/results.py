"""Result files written atomically (temporary file + rename), and the rules of the results tree.

Nothing half-written is ever left behind: each writer writes to a temporary
file in the destination directory and renames it over the target. The
temporary names carry the writer's process id (``.<name>.gantry-tmp-<pid>-<random>``),
so files left by a killed run are recognized and removed by
:func:`clean_stray_temporaries` once that process is gone; no reader ever
opens them. Files get mode 0666 and folders 0777, less the umask (0644 and
0755 with the usual umask 022), like files written by ``open``.

:func:`inside` builds every output path: each component must be a safe name
and the resolved path must stay inside the results root.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import shutil
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping

import numpy as np

from gantry.errors import ConfigError

#: Infix of temporary file and folder names: ``.<name>.gantry-tmp-<pid>-<random>``.
TEMP_TAG = ".gantry-tmp-"
_TEMP = re.compile(r"^\..*\.gantry-tmp-(\d+)-[^/]*$")
_COMPONENT = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]*")


def umask() -> int:
    """The process's umask (read without changing it where /proc allows)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    old = os.umask(0o022)
    os.umask(old)
    return old


def file_mode() -> int:
    """Mode of a new result file: 0666 less the umask."""
    return 0o666 & ~umask()


def dir_mode() -> int:
    """Mode of a new result folder: 0777 less the umask."""
    return 0o777 & ~umask()


def temp_prefix(name: str) -> str:
    """Prefix of a temporary sibling of ``name`` written by this process."""
    return f".{name}{TEMP_TAG}{os.getpid()}-"


#: While a runner stage writes, the resolved results root (set by :func:`writes_confined_to`, inherited by workers).
CONFINE_ENV = "GANTRY_WRITES_CONFINED_TO"


@contextmanager
def writes_confined_to(root: str | os.PathLike[str]) -> Iterator[Path]:
    """Within the block, every result write and removal must land inside ``root`` (links resolved at that moment).

    The runner wraps each stage in it. The root goes into the environment, so the worker processes the
    stage spawns check the same root. A link put into the results tree while a run goes on (after
    :meth:`gantry.runner.options.RunOptions.check_tree` looked) is then refused when a file would be
    written through it, instead of writing outside (issue 25).
    """
    base = Path(root).resolve()
    old = os.environ.get(CONFINE_ENV)
    os.environ[CONFINE_ENV] = str(base)
    try:
        yield base
    finally:
        if old is None:
            os.environ.pop(CONFINE_ENV, None)
        else:
            os.environ[CONFINE_ENV] = old


def confined(path: str | os.PathLike[str]) -> Path:
    """``path``, after checking that its folder, links resolved now, lies inside the confining results root.

    Only the folder is resolved: a write replaces, and a removal removes, a link at ``path`` itself,
    never its target. Without :func:`writes_confined_to` active (a user's own script) nothing is checked.

    Raises
    ------
    ConfigError
        If the folder resolves outside the root or through a link loop; nothing is written or removed.
    """
    path = Path(path)
    _check_folder(path.parent, path)
    return path


def _check_folder(folder: Path, named: Path) -> None:
    """``folder``, links resolved now, lies inside the confining root (if one is active); ``named`` is reported."""
    root = os.environ.get(CONFINE_ENV)
    if not root:
        return
    try:
        where = folder.resolve()
    except RuntimeError:                 # Python 3.11: a symbolic link loop
        raise ConfigError(f"result path {named} lies below a symbolic link loop; nothing was written.") from None
    if not where.is_relative_to(root):
        shown = where if named == folder else where / named.name
        raise ConfigError(f"result path {named} resolves to {shown}, outside the results root {root} "
                          "(a link put into the results tree during the run?); gantry writes only inside the "
                          "results root and wrote nothing there.")


def result_dir(path: str | os.PathLike[str]) -> Path:
    """Create the result folder ``path`` (and its parents) inside the confining root (:func:`confined`)."""
    path = Path(path)
    _check_folder(path, path)
    path.mkdir(parents=True, exist_ok=True)
    return path


def remove_result(path: str | os.PathLike[str]) -> None:
    """Remove the result file ``path`` if it is there, inside the confining root (:func:`confined`) and gantry's own
    (:func:`check_replaceable`)."""
    check_replaceable(confined(path))
    Path(path).unlink(missing_ok=True)


#: How each kind of file gantry writes begins. An existing file at a result path that does not begin so
#: was put there by someone else and is never replaced (issue 25); an empty file is replaced.
OWN_SIGNATURES: dict[str, re.Pattern[bytes]] = {
    ".json": re.compile(rb"\s*[\[{]"),
    ".npz": re.compile(rb"PK\x03\x04"),
    ".mcap": re.compile(rb"\x89MCAP"),
    ".png": re.compile(rb"\x89PNG\r\n"),
    ".svg": re.compile(rb"<\?xml |<svg"),
    ".md": re.compile(rb"# gantry "),
    ".csv": re.compile(rb"[A-Za-z_][\w.:%()/ -]*(,[\w.:%()/ -]*)*\r?\n"),   # a header of column names
    ".key": re.compile(rb"[0-9a-f]{16,64}\n"),
    ".yaml": re.compile(rb"# [\w.+-]+: "),                                # "# GS2-tuned: tuned by gantry tune"
    ".db": re.compile(rb"SQLite format 3\x00"),
}


def check_replaceable(path: str | os.PathLike[str], data: bytes | None = None) -> None:
    """Refuse to replace ``path`` unless it is absent, empty, or begins like the file gantry writes there.

    The rule of design folders (their ``.gantry-design`` marker) for single files: the beginning of each
    kind of result file (:data:`OWN_SIGNATURES`, by suffix) is its marker; a file whose first line is that
    of the new ``data`` (a CSV with the same header) is gantry's too. A link or a folder at the path is
    refused. Files of other kinds are not checked.

    Raises
    ------
    ConfigError
        Naming the file; gantry does not replace it.
    """
    path = Path(path)
    if not (path.is_symlink() or path.exists()):
        return
    if path.is_symlink() or not path.is_file():
        raise ConfigError(f"{path} exists and is not a regular file; gantry does not replace it. Move it away or "
                          "choose another --results folder.")
    sig = OWN_SIGNATURES.get(path.suffix)
    if sig is None:
        return
    with open(path, "rb") as fh:
        head = fh.read(512)
    same_first_line = data is not None and head.split(b"\n", 1)[0] == data[:512].split(b"\n", 1)[0]
    if head and not sig.match(head) and not same_first_line:
        raise ConfigError(f"{path} exists and was not written by gantry (it does not begin like the "
                          f"{path.suffix.lstrip('.')} files gantry writes); gantry does not replace it. Move it away "
                          "or choose another --results folder.")


def make_temp_dir(parent: Path, name: str) -> Path:
    """A new temporary folder beside ``parent/name`` (mode 0777 less the umask)."""
    _check_folder(Path(parent), Path(parent) / name)
    tmp = Path(tempfile.mkdtemp(prefix=temp_prefix(name), dir=parent))
    os.chmod(tmp, dir_mode())
    return tmp


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:      # a process of another user has that pid
        return True
    return True


def clean_stray_temporaries(folder: str | os.PathLike[str], *, recursive: bool = True) -> list[Path]:
    """Remove temporary files and folders left in ``folder`` by gantry processes that no longer run.

    Returns the removed paths. Temporaries of running processes (another
    gantry on the same results) are left alone.
    """
    folder = Path(folder)
    removed: list[Path] = []
    if not folder.is_dir() or folder.is_symlink():
        return removed
    for entry in list(folder.iterdir()):
        m = _TEMP.match(entry.name)
        if m and not _pid_alive(int(m.group(1))):
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry, ignore_errors=True)
            else:
                entry.unlink(missing_ok=True)
            removed.append(entry)
        elif recursive and entry.is_dir() and not entry.is_symlink():
            removed += clean_stray_temporaries(entry)
    return removed


def inside(root: str | os.PathLike[str], *parts: str) -> Path:
    """``root/part/...``, refusing a part that is not a safe name or a result outside the resolved root.

    Raises
    ------
    ConfigError
        If a part is empty, ``.``/``..``, contains a separator or other
        characters than ``A-Z a-z 0-9 _ . + -``, or if the resolved path
        (symbolic links followed) leaves the resolved root.
    """
    root = Path(root)
    for part in parts:
        if not isinstance(part, str) or len(part) > 255 or not _COMPONENT.fullmatch(part):
            raise ConfigError(f"{part!r} is not a safe file or folder name for a result under {root}.")
    path = root.joinpath(*parts)
    try:
        base, resolved = root.resolve(), path.resolve()
    except RuntimeError:                     # Python 3.11: a symbolic link loop
        raise ConfigError(f"result path {path} is (or lies below) a symbolic link loop.") from None
    if not resolved.is_relative_to(base):
        raise ConfigError(f"result path {path} resolves to {resolved}, outside the results root {base}.")
    return path


def read_regular(path: str | os.PathLike[str], max_bytes: int) -> bytes:
    """Up to ``max_bytes`` + 1 bytes of an input file that must be a regular file.

    Opened non-blocking and checked with ``fstat`` before it is read: a FIFO, a device or a socket given as an
    experiment or a baseline would otherwise block ``open()`` or ``read()`` forever.

    Raises
    ------
    OSError
        The file cannot be opened, or is not a regular file (``strerror`` says which kind it is).
    """
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = ("a folder" if stat.S_ISDIR(mode) else "a FIFO (named pipe)" if stat.S_ISFIFO(mode)
                    else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "a socket" if stat.S_ISSOCK(mode)
                    else "not a regular file")
            raise OSError(0, f"it is {kind}, not a regular file", str(path))
        with os.fdopen(os.dup(fd), "rb") as fh:
            return fh.read(max_bytes + 1)
    finally:
        os.close(fd)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        if np.iscomplexobj(obj):
            return {"real": obj.real.tolist(), "imag": obj.imag.tolist()}
        return obj.tolist()
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, complex):
        return {"real": obj.real, "imag": obj.imag}
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"Object of type {type(obj).__name__} is not JSON serializable")


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; create parent directories."""
    path = confined(path)
    if os.environ.get(CONFINE_ENV):      # within a runner stage: never replace a user's file
        check_replaceable(path, data)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=temp_prefix(path.name), dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, file_mode())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError) and exc.filename is None:
            raise with_filename(exc, path) from exc
        raise
    return path


def with_filename(exc: OSError, path: str | os.PathLike[str]) -> OSError:
    """``exc`` with ``path`` as its file name (a failed ``write`` or ``fsync`` names none; ENOSPC is one)."""
    return type(exc)(exc.errno, exc.strerror, os.fspath(path))


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def to_json(obj: Any) -> str:
    """Serialize ``obj`` (numpy arrays and complex numbers allowed) to JSON text."""
    return json.dumps(obj, indent=2, default=_json_default, allow_nan=True) + "\n"


def write_json(path: str | os.PathLike[str], obj: Any) -> Path:
    """Write ``obj`` as indented JSON atomically."""
    return atomic_write_text(path, to_json(obj))


def write_csv(path: str | os.PathLike[str], rows: Iterable[Mapping[str, Any]],
              columns: list[str] | None = None) -> Path:
    """Write dict rows as CSV atomically (columns default to the first row's keys)."""
    rows = list(rows)
    if columns is None:
        columns = list(rows[0].keys()) if rows else []
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})
    return atomic_write_text(path, buf.getvalue())


def write_npz(path: str | os.PathLike[str], **arrays: np.ndarray) -> Path:
    """Write arrays to an ``.npz`` file atomically."""
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return atomic_write_bytes(path, buf.getvalue())
