"""Output folders: checked before a run, locked while written, committed atomically.

One home for what every command does with the folder it writes (``docs/reliability.md``):

* :func:`check_writable` -- before any simulation: the path (or the folder that would hold
  it) must be a writable folder; a file in the way or a read-only folder is a one-line
  :class:`~telecrane.errors.ConfigError`, not an error after the run.
* :class:`FolderLock` -- an exclusive ``fcntl.flock`` on ``DIR/.telecrane.lock`` for as long as
  a sweep, a tuning or a reproduction writes ``DIR``; a second process is refused at once
  with the first one's pid (the kernel drops the lock when a process dies, even by
  ``kill -9``, so a stale lock file never blocks).
* :func:`staged_folder` -- build a folder under a temporary name beside its destination, then
  rename it into place: after Ctrl-C or a crash the destination holds either the whole
  result or nothing from this run.
* :func:`atomic_write_bytes` / :func:`atomic_write_text` -- one file, the same way; the file
  gets the usual ``0666 & ~umask`` mode (not ``mkstemp``'s 0600).
* :func:`os_error_line` -- an :class:`OSError` as one line naming the path and the fix.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path

from telecrane.errors import ConfigError

__all__ = [
    "LOCK_NAME",
    "FolderBusyError",
    "FolderLock",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_writable",
    "is_empty",
    "os_error_line",
    "remove_contents",
    "staged_folder",
]

#: The lock file inside a locked folder (never counts as content, never deleted by --force).
LOCK_NAME = ".telecrane.lock"
_PARTIAL = ".partial-"


class FolderBusyError(ConfigError):
    """Another process holds the lock of an output folder."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# ------------------------------------------------------------------------------ messages
_HINTS = {
    errno.EACCES: "permission denied; choose a folder you can write to or fix its permissions",
    errno.EPERM: "operation not permitted; choose a folder you can write to",
    errno.EROFS: "read-only file system; choose a folder on a writable disk",
    errno.ENOSPC: "no space left on the device; free some space or choose another disk",
    errno.EDQUOT: "disk quota exceeded; free some space or choose another disk",
    errno.ENOTDIR: "a part of this path is a file, not a folder; choose another path",
    errno.EISDIR: "this is a folder, a file was expected; give the path of a file",
    errno.ENOENT: "no such file or folder; check the path",
    errno.EEXIST: "already exists; choose another path",
    errno.ENAMETOOLONG: "the file name is too long; choose a shorter path",
}


def os_error_line(exc: OSError) -> str:
    """One line for an :class:`OSError`: the path(s), what went wrong and how to fix it."""
    paths = [str(p) for p in (exc.filename, exc.filename2) if p is not None]
    what = exc.strerror or type(exc).__name__
    hint = _HINTS.get(exc.errno or -1)
    text = f"{' -> '.join(paths)}: " if paths else ""
    if hint:
        return f"{text}{hint} ({what})"
    detail = str(exc) if not exc.strerror else what
    return f"{text}{detail} ({type(exc).__name__})"


# ------------------------------------------------------------------------------ checks
def is_empty(folder: str | Path) -> bool:
    """True when ``folder`` is absent or holds nothing but a lock file or staging folders."""
    p = Path(folder)
    if not p.is_dir():
        return True
    return all(c.name == LOCK_NAME or _PARTIAL in c.name for c in p.iterdir())


def check_writable(path: str | Path, what: str = "--out") -> Path:
    """Check, before any work, that ``path`` is (or can be created as) a writable folder.

    Walks up to the nearest existing ancestor; it must be a folder in which a file can be
    created (probed with a temporary file, so ACLs and read-only mounts count).

    Raises
    ------
    ConfigError
        ``path`` is a file, a part of it is a file, or the folder is not writable; the
        message names the path and the fix.
    """
    p = Path(path)
    cur = p
    while not (cur.exists() or cur.is_symlink()):
        if cur.parent == cur:
            break
        cur = cur.parent
    if not cur.is_dir():
        if cur == p:
            raise ConfigError(f"{what} {p}: exists and is a file, not a folder; choose a folder")
        raise ConfigError(
            f"{what} {p}: {cur} is a file, not a folder, so {p} cannot be created there; "
            "choose another path"
        )
    try:
        with tempfile.TemporaryFile(dir=cur):
            pass
    except OSError as exc:
        where = "the folder" if cur == p else f"its nearest existing folder {cur}"
        hint = _HINTS.get(exc.errno or -1, exc.strerror or str(exc))
        raise ConfigError(f"{what} {p}: cannot write in {where}: {hint}") from None
    return p


# ------------------------------------------------------------------------------ lock
class FolderLock:
    """Exclusive lock of an output folder while one process writes it.

    Usage::

        with FolderLock(out, what="--out"):
            ...  # write into out

    The folder is created if needed. A second lock on the same folder (another process, or
    this one) raises :class:`FolderBusyError` at once, naming the holder's pid. The lock file
    is deleted on release (a process killed by ``kill -9`` leaves it, unlocked: the next
    process takes it over). Without ``fcntl`` (Windows) the lock is a no-op.
    """

    def __init__(self, folder: str | Path, what: str = "--out") -> None:
        self.folder = Path(folder)
        self.what = what
        self._fd: int | None = None

    @property
    def path(self) -> Path:
        """The lock file."""
        return self.folder / LOCK_NAME

    def __enter__(self) -> FolderLock:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not on Windows
            return self
        self.folder.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = os.read(fd, 64).decode(errors="replace").strip() or "unknown"
                os.close(fd)
                raise FolderBusyError(
                    f"{self.what} {self.folder}: the folder is in use by another telecrane "
                    f"process (pid {holder}); wait until it finishes, or choose another "
                    f"{self.what}"
                ) from None
            # The holder deletes the file on release: if it did so between our open and our
            # flock, we locked a deleted file; open the new one instead.
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def __exit__(self, *exc: object) -> None:
        if self._fd is None:
            return
        import fcntl

        # Deleted while still held, so no other process can lock this file after us
        # (see the inode check in __enter__); the folder is left without a lock file.
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        fcntl.flock(self._fd, fcntl.LOCK_UN)
        os.close(self._fd)
        self._fd = None


def remove_contents(folder: str | Path, keep: Sequence[str] = (LOCK_NAME,)) -> None:
    """Delete everything inside ``folder`` except the names in ``keep`` (the lock file)."""
    for c in Path(folder).iterdir():
        if c.name in keep:
            continue
        if c.is_dir() and not c.is_symlink():
            shutil.rmtree(c)
        else:
            c.unlink()


# ------------------------------------------------------------------------------ atomic writes
def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file beside it, fsync, rename).

    A reader sees the old file or the new one, never a part. The file's mode is
    ``0666 & ~umask``, as for an ordinary ``open(path, "w")``.
    """
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return p


def atomic_write_text(path: str | Path, text: str) -> Path:
    """:func:`atomic_write_bytes` of UTF-8 text."""
    return atomic_write_bytes(path, text.encode("utf-8"))


@contextlib.contextmanager
def staged_folder(final: str | Path, last: Sequence[str] = ()) -> Iterator[Path]:
    """Yield a temporary folder beside ``final``; on success move its content into ``final``.

    If ``final`` is absent or empty the staged folder is renamed to it (one atomic step).
    If ``final`` holds other files (the caller allowed it, e.g. ``--force``), each staged
    entry replaces its namesake atomically, the names in ``last`` (e.g. ``result.json``, which
    marks a result complete) last of all; other files of ``final`` are left alone. On any
    exception, Ctrl-C included, the staged folder is deleted and ``final`` is untouched.
    """
    dest = Path(final)
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}{_PARTIAL}", dir=dest.parent))
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        _commit(tmp, dest, last)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _commit(tmp: Path, dest: Path, last: Sequence[str]) -> None:
    if dest.is_dir() and not any(dest.iterdir()):
        dest.rmdir()
    if not dest.exists():
        os.rename(tmp, dest)
        return
    entries = sorted(tmp.iterdir(), key=lambda c: c.name in last)
    for c in entries:
        target = dest / c.name
        if c.is_dir() and target.is_dir():
            shutil.rmtree(target)
        os.replace(c, target)
    tmp.rmdir()
