"""Atomic file writing: a reader sees either the old file or the complete new one, never a part.

The data goes to a temporary file in the target's directory (same file system, so ``os.replace`` is
an atomic rename), is flushed and fsync'ed, then renamed over the target. If the writer raises,
the temporary file is removed and an existing target is left untouched.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import IO, Iterator


def _fsync_path(p: Path) -> None:
    with open(p, "rb+") as fh:
        os.fsync(fh.fileno())


def _fsync_dir(d: Path) -> None:
    try:
        fd = os.open(d, os.O_RDONLY)
    except OSError:  # some platforms cannot open directories
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_write(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path (same directory, same suffix) to write; on success it replaces ``path``.

    For writers that take a file name (pyarrow, scipy.io.savemat, asammdf)::

        with atomic_write("run.parquet") as tmp:
            pq.write_table(table, tmp)
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=f".tmp{target.suffix}", dir=target.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        _fsync_path(tmp)
        if target.exists():  # keep the permissions of the file being replaced
            os.chmod(tmp, target.stat().st_mode & 0o7777)
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
        _fsync_dir(target.parent)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "w", encoding: str | None = "utf-8",
                newline: str | None = None) -> Iterator[IO]:
    """``open`` for writing, atomically (``mode`` ``"w"`` or ``"wb"``)."""
    if mode not in ("w", "wb"):
        raise ValueError("atomic_open writes whole files: mode 'w' or 'wb'")
    with atomic_write(path) as tmp:
        kw = {} if "b" in mode else {"encoding": encoding, "newline": newline}
        with open(tmp, mode, **kw) as fh:
            yield fh


def write_text(path: str | Path, text: str) -> None:
    with atomic_open(path, "w") as fh:
        fh.write(text)


def write_bytes(path: str | Path, data: bytes) -> None:
    with atomic_open(path, "wb") as fh:
        fh.write(data)


def check_writable(path: str | Path, field: str | None = None) -> Path:
    """Refuse an output path that cannot be written, before the work that fills it starts: a
    directory, a path below a file, or a directory where no file can be made (read-only, a system
    directory, no permission). The test is a real file made and removed where the output's
    directory is (or its nearest existing parent, which ``atomic_write`` would extend), so it holds
    for root and on read-only mounts. Returns the path."""
    from judder.errors import ModelError
    p = Path(path)
    if str(path) == "" or p.name in ("", ".", ".."):
        raise ModelError(f"output path {str(path)!r} names no file", field=field)
    if p.is_dir():
        raise ModelError(f"cannot write {p}: it is a directory", field=field)
    parent = p.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise ModelError(f"cannot write {p}: {parent} is a file, not a directory", field=field)
    try:
        fd, name = tempfile.mkstemp(prefix=".judder-check.", dir=parent)
    except OSError as exc:
        raise ModelError(f"cannot write {p}: no file can be made in {parent} ({exc.strerror})",
                         field=field) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(name)
    return p
