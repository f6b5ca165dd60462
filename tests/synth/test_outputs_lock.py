"""The output lock when the file system refuses: no descriptor left open, a clean error."""

import errno
import os

import pytest

from pbrlang.synth import outputs
from pbrlang.synth.outputs import OutputError, OutputLock


def open_fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def test_a_file_system_without_locks_is_a_clean_error_and_leaks_nothing(tmp_path, monkeypatch):
    def no_locks(fd, op):
        raise OSError(errno.ENOLCK, os.strerror(errno.ENOLCK))

    monkeypatch.setattr(outputs.fcntl, "flock", no_locks)
    before = open_fds()
    with pytest.raises(OutputError, match="cannot lock the output: No locks available"):
        OutputLock(tmp_path, "maze").__enter__()
    assert open_fds() == before


def test_the_lock_holds_when_its_pid_cannot_be_written(tmp_path, monkeypatch):
    """A full disk may refuse the pid; the lock is held without it and released at the end."""
    def full(fd, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    before = open_fds()
    with monkeypatch.context() as m:
        m.setattr(outputs.os, "write", full)
        held = OutputLock(tmp_path, "maze").__enter__()
    with pytest.raises(OutputError, match="another pbrlang synth is writing 'maze'"):
        OutputLock(tmp_path, "maze").__enter__()
    held.__exit__(None, None, None)
    assert open_fds() == before
    with OutputLock(tmp_path, "maze"):
        pass
