"""Where a synthesis run writes: checked before the search, locked during it, never a
better program replaced.

``<out>/<name>.pbr`` and ``<out>/<name>.json`` are written at the end of the run
(atomically).  Before the search, :func:`check_dir` makes sure the directory can
be written, so a bad ``--out`` fails at once rather than after hours; while the
run lasts it holds :class:`OutputLock`, so a second run of the same task into the
same directory is refused instead of one overwriting the other.  A run whose
result is worse than the verified one already there (:func:`better`) writes
beside it (``<name>.2.pbr``, ...) unless told to overwrite.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import NamedTuple

try:
    import fcntl
except ImportError:  # not POSIX: no lock
    fcntl = None


class OutputError(Exception):
    """The output directory cannot be used (a file in the way, no permission, a lock)."""


def check_dir(out_dir: Path) -> None:
    """Create ``out_dir`` if needed and make sure files can be written into it."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"{out_dir}: exists and is not a directory") from None
    except NotADirectoryError:
        raise OutputError(f"{out_dir}: a part of the path is a file, not a directory") from None
    except OSError as e:
        raise OutputError(f"{out_dir}: cannot create the output directory: {e.strerror or e}") from None
    if not out_dir.is_dir():
        raise OutputError(f"{out_dir}: exists and is not a directory")
    if not os.access(out_dir, os.W_OK | os.X_OK):
        raise OutputError(f"{out_dir}: the output directory is not writable")


class OutputLock:
    """An exclusive lock on ``<out>/.<name>.lock`` for the length of a run.

    The lock is the operating system's (``flock``), so a run that is killed leaves
    no stale lock; the empty lock file itself stays.
    """

    def __init__(self, out_dir: Path, name: str):
        self.path = out_dir / f".{name}.lock"
        self.fd: int | None = None

    def __enter__(self) -> "OutputLock":
        if fcntl is None:
            return self
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o644)  # never a planted link
        except OSError as e:
            raise OutputError(f"{self.path}: cannot create the lock file: {e.strerror or e}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 32).decode(errors="replace").strip()
            os.close(fd)
            who = f" (pid {holder})" if holder.isdigit() else ""
            raise OutputError(f"another pbrlang synth{who} is writing {self.path.name[1:-5]!r} to "
                              f"{self.path.parent}: wait for it, or give this run another --out") from None
        except OSError as e:  # a file system without locks (ENOLCK, some network mounts)
            os.close(fd)
            raise OutputError(f"{self.path}: cannot lock the output: {e.strerror or e}") from None
        try:  # the pid only names the holder in another run's message: the lock is held without it
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError:
            pass
        self.fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self.fd is not None:
            os.close(self.fd)  # releases the lock
            self.fd = None


def _rank(record: dict) -> tuple[bool, float]:
    """What "better" compares: solved first, then the evaluation reward (an unevaluated
    program ranks below every evaluated one)."""
    reward = record.get("eval_reward")
    return record.get("status") == "solved", reward if isinstance(reward, (int, float)) else float("-inf")


def better(old: dict, new: dict) -> bool:
    """Whether the result ``old`` already written is better than ``new``."""
    return _rank(old) > _rank(new)


def existing_record(json_path: Path) -> dict | None:
    """The record at ``json_path`` if there is a readable one, else None."""
    try:
        record = json.loads(json_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    return record if isinstance(record, dict) else None


class Paths(NamedTuple):
    program: Path
    record: Path
    kept: Path | None
    """The better program left in place (the new one went beside it), or None."""
    unrecorded: bool = False
    """Whether ``kept`` was left in place because its record is missing or unreadable
    (so it cannot be compared), rather than because the record says it is better."""


def paths_for(out_dir: Path, name: str, record: dict, overwrite: bool) -> Paths:
    """Where the result ``record`` goes: ``<name>.pbr/.json``, or beside a better one."""
    prog, rec = out_dir / f"{name}.pbr", out_dir / f"{name}.json"
    if overwrite or not prog.is_file():  # a directory in the way is no program to keep
        return Paths(prog, rec, None)
    old = existing_record(rec)
    # A program without a readable record may be a verified one whose record was lost or
    # damaged: it is kept too, as a better one is (never replaced without --overwrite).
    if old is not None and not better(old, record):
        return Paths(prog, rec, None)
    for k in range(2, 10_000):
        p, r = out_dir / f"{name}.{k}.pbr", out_dir / f"{name}.{k}.json"
        if not p.exists() and not r.exists():
            return Paths(p, r, prog, unrecorded=old is None)
    raise OutputError(f"{out_dir}: too many results of {name!r} beside each other; remove some")
