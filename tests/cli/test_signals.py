"""Stopping `pbrlang synth` by a signal, as a terminal, `timeout`, systemd or a scheduler does.

Each case signals a run in the middle of a large MCTS round (a leaf search of
300,000 candidates on a task that cannot be solved), to the main process or to
its whole process group, with one worker or a pool of two.  The run must end
within a couple of seconds with 128 + the signal, having written a program that
parses and a record that holds the same program.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pbrlang.lang.parser import parse
from tests.cli.test_synth_cli import task_toml

STOP_S = 5.0
"""How long a stopped run may take to write its results and exit (it takes well under a
second on an idle machine; a hang is the regression, and the test machine may be loaded)."""


def unsolvable_task(tmp_path: Path) -> Path:
    """CleanHouse without pickUp(marker), which no program solves, in MCTS rounds of one
    leaf search of 300,000 candidates each."""
    task = tmp_path / "nopick.toml"
    task.write_text(task_toml(env="karel-cleanhouse", actions=["move", "turnLeft", "turnRight", "put(marker)", "return"],
                              predicates=["frontIsClear", "leftIsClear", "rightIsClear", "present(marker)"],
                              sim_candidates=300_000, mcts_batch=2))
    return task


def start(tmp_path: Path, *args: str) -> subprocess.Popen:
    """``pbrlang synth`` in its own process group, returned once its search has started."""
    task = unsolvable_task(tmp_path)
    proc = subprocess.Popen(
        [sys.executable, "-m", "pbrlang", "synth", str(task), "--out", str(tmp_path), "--no-sketch",
         "--time-budget", "120", "--eval-seeds", "5", "--json", *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )
    first = proc.stderr.readline()  # on a pipe, synth says when its search starts
    assert first.startswith("searching: nopick"), first
    time.sleep(1.0)  # well into the first round (workers started, leaf searches running)
    return proc


def assert_written(tmp_path: Path, out: str) -> dict:
    """The .pbr parses, its program is the record's, and the record is what was printed."""
    rec = json.loads((tmp_path / "nopick.json").read_text())
    assert rec == json.loads(out)
    pbr = (tmp_path / "nopick.pbr").read_text()
    assert pbr.endswith(rec["program"]) and parse(pbr).body == parse(rec["program"]).body
    assert not list(tmp_path.glob(".*.tmp"))
    return rec


@pytest.mark.parametrize("workers", ["1", "2"])
@pytest.mark.parametrize("to", ["main", "group"])
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_mid_round_writes_the_best_program_and_exits_at_once(tmp_path, sig, to, workers):
    proc = start(tmp_path, "--workers", workers)
    sent = time.perf_counter()
    if to == "group":
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    out, errs = proc.communicate(timeout=60)
    took = time.perf_counter() - sent
    assert proc.returncode == 128 + sig, errs
    assert took < STOP_S, f"{took:.1f} s to stop"
    rec = assert_written(tmp_path, out)
    assert rec["status"] == "interrupted"
    # SIGINT evaluates the best program so far; SIGTERM skips that to end at once
    assert rec["evaluated"] == (sig == signal.SIGINT)


def test_a_signal_to_one_worker_stops_the_run_as_one_to_the_main_process(tmp_path):
    proc = start(tmp_path, "--workers", "2")
    worker = int(Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()[0])
    os.kill(worker, signal.SIGTERM)
    out, errs = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, errs
    assert assert_written(tmp_path, out)["status"] == "interrupted"


def test_a_killed_worker_ends_the_run_with_its_best_program_and_status_1(tmp_path):
    proc = start(tmp_path, "--workers", "2")
    worker = int(Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()[0])
    os.kill(worker, signal.SIGKILL)
    out, errs = proc.communicate(timeout=60)
    assert proc.returncode == 1 and "worker 0 died" in errs and "internal error" not in errs, errs
    assert "died" in assert_written(tmp_path, out)["error"]


def test_a_second_ctrl_c_skips_the_evaluation(tmp_path):
    """The first Ctrl-C stops the search and announces the evaluation; the second skips it."""
    proc = start(tmp_path, "--workers", "1", "--eval-seeds", "1000000")
    proc.send_signal(signal.SIGINT)
    time.sleep(1.0)  # a repeat within REPEAT_S would be the same Ctrl-C, seen twice
    proc.send_signal(signal.SIGINT)
    out, errs = proc.communicate(timeout=60)
    assert proc.returncode == 130, errs
    assert "Ctrl-C again to skip" in errs and "evaluation is skipped" in errs
    rec = assert_written(tmp_path, out)
    assert rec["evaluated"] is False and rec["eval_reward"] is None
    assert "not evaluated" in (tmp_path / "nopick.pbr").read_text()


def test_what_each_signal_asks_for():
    """A group's Ctrl-C reaches the main process once from the terminal and once from each
    worker: repeats within REPEAT_S are that one Ctrl-C; a later one skips the evaluation."""
    from pbrlang.synth.stops import REPEAT_S, Stops

    once = Stops()
    once._handle(signal.SIGINT, None)
    once._handle(signal.SIGINT, None)  # the same Ctrl-C, passed on by a worker
    assert once.requested() and once.signal == signal.SIGINT and not once.skip_evaluation
    once._first -= REPEAT_S
    once._handle(signal.SIGINT, None)
    assert once.skip_evaluation
    term = Stops()
    term._handle(signal.SIGTERM, None)
    assert term.signal == signal.SIGTERM and term.skip_evaluation
    late = Stops()
    late.evaluating = True  # the search had ended by itself
    late._handle(signal.SIGINT, None)
    assert late.skip_evaluation


def gone(pid: int) -> bool:
    """The process has exited (a zombie left for its new parent to reap counts as exited)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return True
    return state in ("Z", "X")


def test_workers_end_when_the_main_process_is_killed_outright(tmp_path):
    """SIGKILL gives the main process no chance to end its workers: each sees its pipe to
    the main process close (no worker holds another's end) and exits by itself."""
    proc = start(tmp_path, "--workers", "2")
    workers = [int(p) for p in Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()]
    assert len(workers) == 2
    proc.kill()
    proc.wait(timeout=10)  # not communicate(): a worker still alive holds its pipes open
    proc.stdout.close()
    proc.stderr.close()
    deadline = time.perf_counter() + STOP_S
    while time.perf_counter() < deadline and not all(gone(w) for w in workers):
        time.sleep(0.05)
    assert all(gone(w) for w in workers), [w for w in workers if not gone(w)]


def test_a_program_that_leaves_its_workers_running_still_exits_at_once():
    """Workers pass SIGTERM on instead of dying of it, so multiprocessing's exit-time
    terminate-and-join would wait for them for ever; pbrlang's exit hook kills them first."""
    code = (
        "import os, time\n"
        "from pbrlang import parallel\n"
        "def idle(conn):\n"
        "    parallel._worker_signals()\n"
        "    conn.recv()\n"
        "if __name__ == '__main__':\n"
        "    ctx = parallel.mp.get_context('fork')\n"
        "    conns, procs = [], []\n"
        "    for _ in range(2):\n"
        "        parallel._start_worker(ctx, idle, (), conns, procs)\n"
        "    time.sleep(0.3)\n"
        "    print(*(p.pid for p in procs), flush=True)\n"
    )
    script_started = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert time.perf_counter() - script_started < STOP_S + 5
    workers = [int(w) for w in done.stdout.split()]
    assert len(workers) == 2 and all(gone(w) for w in workers)
