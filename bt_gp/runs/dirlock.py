"""One writer per folder: an OS lock on a lock file inside the folder, with a record of who holds it.

A command that writes a folder (an evolution run's run directory, a campaign's folder, a report's output folder)
holds :class:`DirLock` on it while it writes. The lock is ``fcntl.flock`` on ``FOLDER/.lock``: the kernel releases it
when the holding process ends, however it ends (``kill -9``, a crash, a reboot), so a lock file whose lock can be
taken is stale by construction. The file holds the holder's record (pid, host, start time, command line), which
names the holder when a second writer is refused (:class:`DirLockedError`, one line) and, when it is found in a
lock file nobody holds, is logged as a warning (logger ``bt_gp.runs.dirlock``) before the lock is taken over. A lock
released normally deletes its file, so a finished folder holds no ``.lock``.

Within one process the lock is re-entrant (a campaign holds its folder while its report writes there); a forked
child (a worker process) does not inherit it: its copies of the lock files are closed after the fork, so only the
process that took a lock holds it. ``flock`` works on local file systems and, on Linux, over NFS (emulated with
byte-range locks).
"""

from __future__ import annotations

import errno
import fcntl
import json
import logging
import os
import socket
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

LOCK_FILE = ".lock"
log = logging.getLogger(__name__)


class DirLockedError(RuntimeError):
    """The folder is being written by another live process (the message names it, in one line)."""


@dataclass(frozen=True)
class Holder:
    """Who holds (or held) a folder's lock: process id, host name, start time (seconds since the epoch) and
    command line."""

    pid: int
    host: str
    started: float
    command: str

    @classmethod
    def this_process(cls) -> Holder:
        argv = list(sys.argv)
        if argv and Path(argv[0]).name == "__main__.py":  # ``python -m package``
            argv[0] = f"-m {Path(argv[0]).parent.name}"
        return cls(os.getpid(), socket.gethostname(), time.time(), " ".join(["python", *argv]))

    @classmethod
    def parse(cls, text: str) -> Holder | None:
        """The holder recorded in a lock file's ``text`` (None if empty or unreadable: a writer that has not
        written its record yet, or a file cut short)."""
        try:
            d = json.loads(text)
            return cls(int(d["pid"]), str(d["host"]), float(d["started"]), str(d.get("command", "")))
        except (ValueError, KeyError, TypeError):
            return None

    def to_json(self) -> str:
        return json.dumps({"pid": self.pid, "host": self.host, "started": self.started, "command": self.command})

    def describe(self) -> str:
        """``pid 123 on host h since 2026-12-17 09:00:00 (python -m experiments evolve ...)``."""
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(self.started))
        return f"pid {self.pid} on host {self.host} since {when}" + (f" ({self.command})" if self.command else "")


@dataclass
class _Held:
    fd: int
    depth: int


_HELD: dict[str, _Held] = {}  # this process's locks, by the folder's real path


def _forget_after_fork() -> None:
    """In a forked child: close the copies of the parent's lock files (the parent keeps its locks)."""
    for held in _HELD.values():
        os.close(held.fd)
    _HELD.clear()


os.register_at_fork(after_in_child=_forget_after_fork)


def _read(fd: int) -> str:
    return os.pread(fd, 4096, 0).decode("utf-8", "replace")


def holder_of(folder: str | Path) -> str | None:
    """Who is writing ``folder``, in words (:meth:`Holder.describe`), or None: nobody holds its lock (no lock
    file, a stale one, or this process's own lock). Reads only: nothing in the folder changes."""
    folder = Path(folder)
    if os.path.realpath(folder) in _HELD:
        return None
    try:
        fd = os.open(folder / LOCK_FILE, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return _wait_for_record(fd)
        return None
    finally:
        os.close(fd)


def _wait_for_record(fd: int) -> str:
    """Who holds a held lock, in words, waiting briefly for a holder that has only just taken it to write its
    record."""
    for _ in range(20):
        holder = Holder.parse(_read(fd))
        if holder is not None:
            return holder.describe()
        time.sleep(0.05)
    return "another process (it has written no record)"


class DirLock:
    """``with DirLock(folder):`` writes ``folder`` as its only writer (created if missing), or raises
    :class:`DirLockedError` naming the live holder, changing nothing in the folder. ``what`` names the folder in
    messages (default its path)."""

    def __init__(self, folder: str | Path, what: str | None = None) -> None:
        self.folder = Path(folder)
        self.what = what or str(self.folder)
        self._key = ""

    def __enter__(self) -> DirLock:
        self.acquire()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.release()

    def acquire(self) -> None:
        if self.folder.exists() and not self.folder.is_dir():
            raise NotADirectoryError(errno.ENOTDIR, "not a folder", str(self.folder))
        self.folder.mkdir(parents=True, exist_ok=True)
        self._key = os.path.realpath(self.folder)
        held = _HELD.get(self._key)
        if held is not None:
            held.depth += 1
            return
        path = self.folder / LOCK_FILE
        while True:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            if not _take(fd):
                holder = _wait_for_record(fd)
                os.close(fd)
                raise DirLockedError(
                    f"{self.what} is being written by {holder}; wait for it to end, or write elsewhere"
                )
            if _same_file(fd, path):
                break
            os.close(fd)  # its holder deleted it on release after we opened it: open the current one
        stale = Holder.parse(_read(fd))
        if stale is not None:
            log.warning("taking over the lock of %s: its holder, %s, is gone", self.what, stale.describe())
        os.ftruncate(fd, 0)
        os.pwrite(fd, Holder.this_process().to_json().encode(), 0)
        _HELD[self._key] = _Held(fd, 1)

    def release(self) -> None:
        held = _HELD.get(self._key)
        if held is None:
            return
        held.depth -= 1
        if held.depth:
            return
        del _HELD[self._key]
        path = self.folder / LOCK_FILE
        if _same_file(held.fd, path):
            os.unlink(path)  # while still locked: a waiter that opened it sees it gone and opens the next one
        os.close(held.fd)


def _take(fd: int, attempts: int = 5) -> bool:
    """Take the exclusive lock of ``fd`` if no other process holds it: a few tries, since :func:`holder_of` holds a
    shared lock for a moment when it looks."""
    for i in range(attempts):
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return True
        except BlockingIOError:
            if i + 1 < attempts:
                time.sleep(0.05)
    return False


def _same_file(fd: int, path: Path) -> bool:
    try:
        now = os.stat(path)
    except FileNotFoundError:
        return False
    mine = os.fstat(fd)
    return (mine.st_dev, mine.st_ino) == (now.st_dev, now.st_ino)
