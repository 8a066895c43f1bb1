"""One writer per directory: an exclusive ``fcntl.flock`` on a lock file inside it.

The kernel releases a ``flock`` when its process dies (a SIGKILL, a node crash ends the
process, an out-of-memory kill), so a killed run never leaves a stale lock: the next
``ibfsi run --resume`` takes it at once.  The holder writes its host and pid into the file,
so a refused second writer can name who holds it.  A holder that ends the work itself
releases with ``remove=True``: the file goes (unlinked while still locked), so a finished
directory holds no lock file naming a dead pid; a file that is still there names a live holder,
or one killed before it could remove it (the kernel has released that one's lock all the same).
An ``acquire`` that locked a file another holder removed meanwhile (it opened the file before
the unlink) notices that the path no longer names its file and takes the lock again on the new
one.  ``flock`` is advisory and per open file:
it excludes every ``ibfsi`` process on the machine, and on network file systems that forward
``flock`` (NFSv4, Lustre with ``flock`` mounts, GPFS) also processes on other nodes.
"""

from __future__ import annotations

import fcntl
import json
import os
from pathlib import Path

from .output import host


class DirLocked(RuntimeError):
    """Another process holds the directory's lock; the message names the directory and it."""


class DirLock:
    """``with DirLock(directory, "run.lock"): ...`` or ``acquire()`` / ``release()``.

    ``acquire`` never blocks: it raises :class:`DirLocked` when another process (or another
    open lock in this process) holds the lock.  The context manager releases with
    ``remove=True``."""

    def __init__(self, directory: Path, name: str = "run.lock", what: str = "run directory"):
        self.dir = Path(directory)
        self.path = self.dir / name
        self.what = what
        self.fd: int | None = None

    def holder(self) -> str:
        try:
            info = json.loads(self.path.read_text() or "{}")
            return f"host {info.get('host', '?')} pid {info.get('pid', '?')}"
        except (OSError, ValueError):
            return "another process"

    def acquire(self) -> "DirLock":
        if self.fd is not None:
            return self
        self.dir.mkdir(parents=True, exist_ok=True)
        while True:
            existed = self.path.exists()
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise DirLocked(f"{self.dir}: the {self.what} is in use by {self.holder()} "
                                f"(lock {self.path.name}); wait for it to end or stop it first") from None
            if self._names(fd):
                break
            os.close(fd)   # its holder removed the file between our open and our lock: lock the new one
        self._existed = existed
        self._previous = os.pread(fd, 4096, 0)
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps({"host": host(), "pid": os.getpid()}).encode(), 0)
        os.fsync(fd)
        self.fd = fd
        return self

    def _names(self, fd: int) -> bool:
        """Whether ``self.path`` is still the file open as ``fd`` (not removed or replaced)."""
        try:
            return os.path.samestat(os.fstat(fd), os.stat(self.path))
        except FileNotFoundError:
            return False

    def release(self, restore: bool = False, remove: bool = False) -> None:
        """Unlock.  ``remove=True`` (the holder ended its work: completed, stopped, failed) deletes
        the lock file first, so no file naming a dead pid is left behind.  ``restore=True`` (a
        refused run) puts back the file's previous content, or deletes it when there was none
        before: the directory is left byte for byte as it was."""
        if self.fd is not None:
            try:
                if remove or (restore and not self._existed):
                    if self._names(self.fd):   # unlinked while still locked: no one can lock it after us
                        os.unlink(self.path)
                elif restore:
                    os.ftruncate(self.fd, 0)
                    os.pwrite(self.fd, self._previous, 0)
                fcntl.flock(self.fd, fcntl.LOCK_UN)
            finally:
                os.close(self.fd)
                self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release(remove=True)

    def __del__(self):
        try:
            self.release()
        except Exception:  # noqa: BLE001  (interpreter shutdown: the kernel drops the lock anyway)
            pass
