"""`pbrlang synth` as a user runs it: small budgets, in a subprocess."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.cli.test_cli import assert_clean_error, pbr

TASKS = Path(__file__).parents[2] / "tasks" / "karel"


def task_toml(**fields) -> str:
    """Task-file text that sets these :class:`~pbrlang.synth.task.Task` fields, in the
    layout this pbrlang reads (its ``KEYS`` say in which table each key lives, if any)."""
    from pbrlang.synth import task as T

    keys = getattr(T, "KEYS", None)
    lines = []
    for attr, value in fields.items():
        if keys is not None:
            k = keys[attr]
            key = f"{k.table}.{k.name or attr}" if k.table else (k.name or attr)
        else:
            key = {"lam": "lambda"}.get(attr, attr)
        lines.append(f"{key} = {json.dumps(value)}")
    return "\n".join(lines) + "\n"


FOURCORNERS = dict(env="karel-fourcorners", sketch="while (not present(marker)) { ??C1 } ??C2",
                   actions=["move", "turnLeft", "turnRight", "put(marker)", "pickUp(marker)", "return"])


def test_synth_fourcorners_json_and_files(tmp_path):
    r = pbr("synth", TASKS / "fourcorners.toml", "--out", tmp_path, "--json", "--eval-seeds", "50")
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout)
    for key in ("task", "method", "seed", "wall_time_s", "candidates", "simulator_steps", "train_reward", "eval_reward", "program"):
        assert key in rec
    assert rec["status"] == "solved" and rec["eval_reward"] == 1.0
    assert (tmp_path / "fourcorners.pbr").read_text().endswith(rec["program"])
    assert json.loads((tmp_path / "fourcorners.json").read_text()) == rec


def test_synth_annotate_and_sketch_flag(tmp_path):
    sketch = tmp_path / "sk.pbr"
    sketch.write_text("while (not present(marker)) { ??C1 } ??C2\n")
    r = pbr("synth", TASKS / "fourcorners.toml", "--sketch", sketch, "--annotate", "--out", tmp_path, "--eval-seeds", "10")
    assert r.returncode == 0, r.stderr
    assert "@pre {" in r.stdout and "solved" in r.stdout
    assert "@post {" in (tmp_path / "fourcorners.pbr").read_text()


def test_synth_bad_inputs(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('env = "karel-harvester"\nsketch = "while (not present(marker)) { ??C1 } ??C2"\nlamda = 1\n')
    assert_clean_error(pbr("synth", bad), "bad.toml:3:1", "unknown key 'lamda'")
    assert_clean_error(pbr("synth", TASKS / "fourcorners.toml", "--sketch", "while (x()) { ??C }"), "bad sketch")
    assert_clean_error(pbr("synth", TASKS / "fourcorners.toml", "--sketch", "??S"), "??S")
    nosketch = tmp_path / "ns.toml"
    nosketch.write_text('env = "karel-harvester"\n')
    assert_clean_error(pbr("synth", nosketch, "--method", "prog"), "completes a given loop sketch")
    assert_clean_error(pbr("synth", nosketch, "--method", "nope"), "unknown --method 'nope'")
    assert_clean_error(pbr("synth", nosketch, "--workers", "0"), "--workers must be at least 1")
    assert_clean_error(pbr("synth", TASKS / "fourcorners.toml", "--method", "pbr", "--sketch", "while (frontIsClear()) { ??C }"),
                       "searches for its own sketch")


def test_synth_a_curriculum_step_on_its_own_takes_its_library_from_lib(tmp_path):
    """A step's ``procedures`` need a library: without one the run stops with a clean error
    (not a search that silently lacks them); ``--lib DIR`` gives it."""
    step = tmp_path / "step.toml"
    step.write_text((TASKS / "fourcorners.toml").read_text().replace('preset = "karel"', 'preset = "karel"\nprocedures = ["walk"]'))
    assert_clean_error(pbr("synth", step, "--out", tmp_path), "'procedures' offers library procedures", "--lib DIR")
    assert_clean_error(pbr("synth", step, "--lib", tmp_path / "nope", "--out", tmp_path), "no such library directory")
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "walk.pbr").write_text("def walk() {\n    move();\n}\n")
    r = pbr("synth", step, "--lib", lib, "--out", tmp_path, "--json", "--eval-seeds", "10", "--max-candidates", "200")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["task"] == "step"


@pytest.mark.parametrize("extra", [(), ("--no-sketch", "--workers", "2")], ids=["prog", "pbr-with-pool"])
def test_synth_sigterm_writes_best_so_far(tmp_path, extra):
    # CleanHouse without pickUp(marker) is never solved, so the search is still running at the signal
    # (the task itself was once solved within the 4 s on a fresh clone)
    task = tmp_path / "nopick.toml"
    task.write_text((TASKS / "cleanhouse.toml").read_text().replace(
        'preset = "karel"', 'preset = "karel"\nactions = ["move", "turnLeft", "turnRight", "put(marker)", "return"]'))
    assert "pickUp" not in task.read_text()
    proc = subprocess.Popen(
        [sys.executable, "-m", "pbrlang", "synth", str(task), "--out", str(tmp_path),
         "--time-budget", "120", "--eval-seeds", "5", "--json", *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    time.sleep(4)
    proc.send_signal(signal.SIGTERM)
    out, errs = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, errs
    rec = json.loads((tmp_path / "nopick.json").read_text())
    assert rec["status"] == "interrupted" and rec == json.loads(out)
    assert (tmp_path / "nopick.pbr").exists()
    assert not list(tmp_path.glob(".*.tmp"))


def test_synth_full_pbr_without_sketch(tmp_path):
    task = tmp_path / "fc.toml"
    task.write_text('env = "karel-fourcorners"\noutput.eval_seeds = 20\nsearch.time_budget_s = 60\n')
    r = pbr("synth", task, "--out", tmp_path, "--json", "--workers", "2")
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout)
    assert rec["method"] == "pbr" and rec["status"] == "solved" and rec["eval_reward"] == 1.0
    assert rec["sketch_found"].startswith("while") and rec["mcts_iterations"] >= 1 and rec["tree_size"] >= 2


def test_synth_baselines_end_by_budget(tmp_path):
    for method in ("enums", "enumr", "enums+prog"):
        r = pbr("synth", TASKS / "cleanhouse.toml", "--method", method, "--max-candidates", "300",
                "--eval-seeds", "3", "--out", tmp_path, "--json", "--workers", "1", "--overwrite")
        assert r.returncode == 3, r.stderr  # unsolved
        rec = json.loads(r.stdout)
        assert rec["method"] == method and rec["status"] == "budget" and rec["candidates"] >= 300
    r = pbr("synth", TASKS / "fourcorners.toml", "--method", "sket+enumr", "--no-sketch", "--max-candidates", "300",
            "--eval-seeds", "3", "--out", tmp_path, "--json", "--workers", "1")
    rec = json.loads(r.stdout)
    assert rec["method_label"] == "PBR_Sket+EnumR" and rec["sketch"] is None


def _slow_task(tmp_path):
    """FourCorners for PBR with a budget no test waits for: a run that gets to search fails the test."""
    task = tmp_path / "slow.toml"
    task.write_text(task_toml(env="karel-fourcorners", time_budget_s=600))
    return task


def test_synth_checks_the_output_directory_before_searching(tmp_path):
    task = _slow_task(tmp_path)
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert_clean_error(pbr("synth", task, "--out", afile), "exists and is not a directory")
    assert_clean_error(pbr("synth", task, "--out", afile / "sub"), "is a file, not a directory")
    if Path("/sys").is_dir():
        assert_clean_error(pbr("synth", task, "--out", "/sys/pbrlang-x"), "cannot create the output directory")


def test_synth_prints_the_program_when_the_results_cannot_be_written(tmp_path):
    (tmp_path / "fourcorners.pbr").mkdir()  # in the way of the program file
    r = pbr("synth", TASKS / "fourcorners.toml", "--out", tmp_path, "--eval-seeds", "5")
    assert r.returncode == 1 and "Traceback" not in r.stderr and "internal error" not in r.stderr
    assert "could not write the results" in r.stderr and "while (not present(marker))" in r.stdout


def test_a_second_synth_of_the_same_task_into_the_same_directory_is_refused(tmp_path):
    from pbrlang.synth.outputs import OutputLock

    with OutputLock(tmp_path, "fourcorners"):  # another run holds it
        assert_clean_error(pbr("synth", TASKS / "fourcorners.toml", "--out", tmp_path, "--eval-seeds", "5"),
                           "another pbrlang synth", f"(pid {os.getpid()})")
    assert not (tmp_path / "fourcorners.pbr").exists()
    r = pbr("synth", TASKS / "fourcorners.toml", "--out", tmp_path, "--eval-seeds", "5")  # released: it runs
    assert r.returncode == 0, r.stderr


def test_a_worse_run_never_replaces_a_better_program_unless_asked(tmp_path):
    assert pbr("synth", TASKS / "fourcorners.toml", "--out", tmp_path, "--eval-seeds", "20").returncode == 0
    solved = (tmp_path / "fourcorners.pbr").read_text()
    r = pbr("synth", TASKS / "fourcorners.toml", "--out", tmp_path, "--eval-seeds", "20", "--max-candidates", "3")
    assert r.returncode == 3, r.stderr  # unsolved
    assert (tmp_path / "fourcorners.pbr").read_text() == solved
    assert json.loads((tmp_path / "fourcorners.json").read_text())["status"] == "solved"
    assert json.loads((tmp_path / "fourcorners.2.json").read_text())["status"] == "budget"
    assert "kept" in r.stderr and "fourcorners.2.pbr" in r.stderr and "--overwrite" in r.stderr
    r = pbr("synth", TASKS / "fourcorners.toml", "--out", tmp_path, "--eval-seeds", "20", "--max-candidates", "3",
            "--overwrite")
    assert r.returncode == 3 and json.loads((tmp_path / "fourcorners.json").read_text())["status"] == "budget"
    assert not (tmp_path / "fourcorners.3.pbr").exists()


def test_an_unsolved_search_writes_a_program_that_parses(tmp_path):
    from pbrlang.lang.parser import parse

    r = pbr("synth", TASKS / "fourcorners.toml", "--out", tmp_path, "--eval-seeds", "5", "--max-candidates", "1", "--json")
    assert r.returncode == 3, r.stderr
    rec = json.loads(r.stdout)
    assert rec["status"] == "budget" and rec["program"].strip()
    assert parse((tmp_path / "fourcorners.pbr").read_text()).body == parse(rec["program"]).body


def test_synth_sketch_argument_that_looks_like_a_path_must_be_a_file(tmp_path):
    assert_clean_error(pbr("synth", TASKS / "fourcorners.toml", "--sketch", "path/that/does/not/exist.pbr"),
                       "path/that/does/not/exist.pbr", "no such file")
    assert_clean_error(pbr("synth", TASKS / "fourcorners.toml", "--sketch", tmp_path / "missing"), "no such file")
    bad = tmp_path / "bad.pbr"
    bad.write_bytes(b"while (\xff) { ??C }\n")
    assert_clean_error(pbr("synth", TASKS / "fourcorners.toml", "--sketch", bad), "bad.pbr:1:8", "not UTF-8")


@pytest.mark.parametrize("flag,value", [
    ("--time-budget", "nan"), ("--time-budget", "0"), ("--time-budget", "inf"), ("--eval-seeds", "0"),
    ("--eval-seeds", "-1"), ("--max-candidates", "0"), ("--lambda", "inf"),
])
def test_synth_command_line_overrides_are_validated(tmp_path, flag, value):
    """Held to the task file's bounds before any search (the slow task would not end)."""
    assert_clean_error(pbr("synth", _slow_task(tmp_path), "--out", tmp_path, flag, value), flag, "must be", value)


def test_synth_lib_with_bad_files_gives_clean_errors(tmp_path):
    step = tmp_path / "step.toml"
    step.write_text(task_toml(**FOURCORNERS, procedures=["walk"]))
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "walk.pbr").write_bytes(b"def walk() {\n    move(); \xff\n}\n")
    assert_clean_error(pbr("synth", step, "--lib", lib, "--out", tmp_path), "walk.pbr:2:13", "not UTF-8")
    (lib / "walk.pbr").write_text("def walk() {\n    move();\n}\n")
    (lib / "dir.pbr").mkdir()
    assert_clean_error(pbr("synth", step, "--lib", lib, "--out", tmp_path), "dir.pbr", "is a directory")
    (lib / "dir.pbr").rmdir()
    outside = tmp_path / "outside.pbr"
    outside.write_text("def turn() {\n    turnLeft();\n}\n")
    (lib / "turn.pbr").symlink_to(outside)
    assert_clean_error(pbr("synth", step, "--lib", lib, "--out", tmp_path), "turn.pbr", "leaves the library directory")


def test_synth_on_a_pipe_prints_plain_progress_lines(tmp_path):
    r = subprocess.run([sys.executable, "-m", "pbrlang", "synth", str(TASKS / "cleanhouse.toml"), "--method", "enumr",
                        "--workers", "1", "--time-budget", "1.5", "--eval-seeds", "3", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=120, env={**os.environ, "PBRLANG_PROGRESS_S": "0.3"})
    assert r.returncode == 3, r.stderr
    lines = r.stderr.splitlines()
    assert lines[0].startswith("searching: cleanhouse EnumR, time budget 1.5 s")
    progress = [line for line in lines if line.startswith("cleanhouse EnumR, best reward")]
    assert len(progress) >= 2 and all("candidates" in line and " s / 1.5 s" in line for line in progress)
    assert "evaluating the program on 3 seeds" in r.stderr


@pytest.mark.parametrize("suite", ["synth", "bench"])
@pytest.mark.parametrize("value", ["0", "-2", "100000"])
def test_workers_out_of_range_is_refused_before_any_pool_starts(tmp_path, monkeypatch, capsys, suite, value):
    """``--workers 100000`` once forked thousands of processes until memory ran out."""
    import pbrlang.parallel
    from pbrlang.cli import MAX_WORKERS, main

    def no_pool(*_):
        raise AssertionError("a worker pool was started")

    monkeypatch.setattr(pbrlang.parallel, "_context", no_pool)
    args = (["synth", str(TASKS / "harvester.toml"), "--no-sketch", "--time-budget", "1", "--out", str(tmp_path)]
            if suite == "synth" else ["bench", "karel", "--out", str(tmp_path)])
    assert main(args + ["--workers", value]) == 2
    err = capsys.readouterr().err
    want = "--workers must be at least 1" if int(value) < 1 else f"--workers must be at most {MAX_WORKERS}, got {value}"
    assert want in err and "Traceback" not in err and "internal error" not in err, err


@pytest.mark.parametrize("record", [None, "{not json", '["a list"]'])
def test_a_program_whose_record_is_missing_or_unreadable_is_kept(tmp_path, record):
    """Without a record to compare with, the program there may be a verified one: keep it."""
    from pbrlang.synth.outputs import paths_for

    (tmp_path / "t.pbr").write_text("move();\n")
    if record is not None:
        (tmp_path / "t.json").write_text(record)
    new = {"status": "budget", "eval_reward": 0.1}
    paths = paths_for(tmp_path, "t", new, overwrite=False)
    assert paths.program == tmp_path / "t.2.pbr" and paths.kept == tmp_path / "t.pbr" and paths.unrecorded
    assert paths_for(tmp_path, "t", new, overwrite=True).program == tmp_path / "t.pbr"
    (tmp_path / "t.json").write_text(json.dumps({"status": "budget", "eval_reward": 0.0}))
    assert paths_for(tmp_path, "t", new, overwrite=False).program == tmp_path / "t.pbr"  # a worse one is replaced


def test_synth_on_a_pipe_prints_progress_inside_a_long_mcts_round(tmp_path):
    """One MCTS round of 300,000-candidate leaf searches outlasts the budget: the plain
    progress lines must still come (they once came only between rounds)."""
    task = tmp_path / "nopick.toml"
    task.write_text(task_toml(env="karel-cleanhouse", actions=["move", "turnLeft", "turnRight", "put(marker)", "return"],
                              predicates=["frontIsClear", "leftIsClear", "rightIsClear", "present(marker)"],
                              sim_candidates=300_000, mcts_batch=2))
    r = subprocess.run([sys.executable, "-m", "pbrlang", "synth", str(task), "--no-sketch", "--workers", "1",
                        "--time-budget", "4", "--eval-seeds", "2", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=120, env={**os.environ, "PBRLANG_PROGRESS_S": "0.5"})
    assert r.returncode == 3, r.stderr
    progress = [line for line in r.stderr.splitlines() if line.startswith("nopick PBR, best reward")]
    assert len(progress) >= 3, r.stderr


def test_a_negative_run_seed_is_refused_as_run_refuses_it():
    r = pbr("synth", str(TASKS / "fourcorners.toml"), "--seed", "-1")
    assert r.returncode == 2 and "--seed must be at least 0, got -1" in r.stderr and "Traceback" not in r.stderr


def test_a_symlink_planted_as_the_lock_file_is_refused_and_its_target_untouched(tmp_path):
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    out = tmp_path / "out"
    out.mkdir()
    (out / ".fourcorners.lock").symlink_to(target)
    r = pbr("synth", str(TASKS / "fourcorners.toml"), "--out", str(out), "--time-budget", "5")
    assert r.returncode == 2 and "lock file" in r.stderr and "Traceback" not in r.stderr
    assert target.read_text() == "keep me"


def test_a_program_that_passes_only_its_training_seeds_is_overfit_and_exits_unsolved(tmp_path):
    """TopOff on one training seed, run seed 4: passed within 14 candidates by a program
    that scores 0.29 on the evaluation seeds; with no validation rounds it stays overfit."""
    task = tmp_path / "topoff.toml"
    task.write_text(task_toml(env="karel-topoff", sketch="while (frontIsClear()) { ??C1 } ??C2", train_seeds=1,
                              validation_rounds=0, eval_seeds=100))
    r = pbr("synth", task, "--seed", "4", "--out", tmp_path, "--workers", "1")
    assert r.returncode == 3, r.stderr
    assert "overfit: train reward 1.0000 (1/1 seeds), eval reward 0.2864 over 100 seeds" in r.stdout
    rec = json.loads((tmp_path / "topoff.json").read_text())
    assert rec["status"] == "overfit" and rec["train_reward"] == 1.0 and rec["eval_reward"] < 0.3


def test_an_overfit_search_with_budget_left_searches_again_and_says_so(tmp_path):
    task = tmp_path / "topoff.toml"
    task.write_text(task_toml(env="karel-topoff", sketch="while (frontIsClear()) { ??C1 } ??C2", train_seeds=1,
                              eval_seeds=100))
    r = pbr("synth", task, "--seed", "4", "--out", tmp_path, "--workers", "1")
    assert r.returncode == 0, r.stderr
    assert "searching again with more validation worlds" in r.stderr
    assert "solved: " in r.stdout and "searched again 1 time with more validation worlds (100)" in r.stdout
