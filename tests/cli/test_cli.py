"""The `pbrlang` command as a user runs it: subprocesses, exit codes, output."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).parents[1] / "data"
FIG26 = DATA / "paper" / "fig26_fourcorners.pbr"


def pbr(*args, cwd=None, stdin=None):
    return subprocess.run(
        [sys.executable, "-m", "pbrlang", *map(str, args)], capture_output=True, text=True, cwd=cwd, input=stdin, timeout=120
    )


def assert_clean_error(r, *fragments):
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert "Traceback" not in r.stderr + r.stdout
    for f in fragments:
        assert f in r.stderr, r.stderr
    assert len(r.stderr.splitlines()) <= 25


def test_run_json(tmp_path):
    r = pbr("run", FIG26, "--env", "karel-fourcorners", "--seeds", "25", "--json")
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout)
    assert rec["mean_reward"] == 1.0 and rec["success_rate"] == 1.0 and rec["episodes"] == 25
    assert rec["min_reward"] == rec["max_reward"] == 1.0 and len(rec["per_episode"]) == 25
    short = json.loads(pbr("run", FIG26, "--env", "karel-fourcorners", "--seeds", "25", "--json", "--no-episodes").stdout)
    assert "per_episode" not in short and {k: v for k, v in short.items() if k != "wall_time_s"} == {
        k: v for k, v in rec.items() if k not in ("per_episode", "wall_time_s")}


def test_run_table_trace_and_render(tmp_path):
    gif = tmp_path / "ep.gif"
    r = pbr("run", FIG26, "--env", "karel-fourcorners", "--seed", "3", "--trace", "--render", gif)
    assert r.returncode == 0, r.stderr
    assert "mean reward" in r.stdout and "put(marker)" in r.stdout and "present(marker)" in r.stdout
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_run_reports_budget_stops(tmp_path):
    p = tmp_path / "spin.pbr"
    p.write_text("while (present(marker)) { turnLeft(); }\n")
    r = pbr("run", p, "--env", "karel-harvester", "--seeds", "3", "--horizon", "40", "--json")
    rec = json.loads(r.stdout)
    assert rec["budget_stops"] == 3 and rec["statuses"] == {"horizon": 3}
    r = pbr("run", p, "--env", "karel-harvester", "--seeds", "3", "--horizon", "40")
    assert "budget stops" in r.stdout and "1:27" in r.stdout


def test_syntax_error_is_positioned(tmp_path):
    p = tmp_path / "bad.pbr"
    p.write_text("while (not present(marker)) {\n    move()\n}\n")
    r = pbr("run", p, "--env", "karel-harvester")
    assert_clean_error(r, f"{p}:2:11: error: expected ';'", "^", "found '}' on line 3")


@pytest.mark.parametrize(
    "content, fragment",
    [
        (b"", "empty program"),
        (b"   \n// only a comment\n", "empty program"),
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00", "binary"),
        (b"move();\xff\xfe", "not UTF-8"),
        (("while (frontIsClear()) {" * 5000 + "move();" + "}" * 5000).encode(), "nesting too deep"),
        (("if (" + "not " * 5000 + "frontIsClear()) move();").encode(), "nesting too deep"),
        (b"move(); ?? ", "holes are written"),
    ],
    ids=["empty", "comment-only", "binary", "bad-utf8", "deep-braces", "deep-not", "bad-hole"],
)
def test_bad_inputs_exit_2_without_traceback(tmp_path, content, fragment):
    p = tmp_path / "in.pbr"
    p.write_bytes(content)
    for cmd in (["run", p, "--env", "karel-harvester"], ["check", p], ["fmt", p]):
        assert_clean_error(pbr(*cmd), fragment)
    assert p.read_bytes() == content  # fmt never touches a file it cannot parse


def test_a_task_file_given_as_a_program_points_to_synth():
    task = Path(__file__).parents[2] / "tasks" / "karel" / "maze.toml"
    before = task.read_bytes()
    for cmd in (["run", task, "--env", "karel-maze"], ["check", task], ["fmt", task]):
        assert_clean_error(pbr(*cmd), "a task or curriculum file, not a .pbr program", f"pbrlang synth {task}")
    assert task.read_bytes() == before


def test_check_against_signature(tmp_path):
    p = tmp_path / "prog.pbr"
    p.write_text("while (not presnt(marker)) {\n    pickUp(key);\n    move(marker);\n}\n")
    r = pbr("check", p, "--env", "karel-harvester")
    assert_clean_error(r, "1:12: error: unknown predicate 'presnt'", "did you mean 'present'", "2:5: error: unknown object 'key'", "3:5: error: skill 'move' takes 0 arguments, got 1")
    assert pbr("check", FIG26, "--env", "karel-fourcorners").returncode == 0


def test_unknown_env_and_bad_env_arg():
    assert_clean_error(pbr("run", FIG26, "--env", "karel-nope"), "unknown env 'karel-nope'", "karel-harvester")
    assert_clean_error(pbr("run", FIG26, "--env", "karel-harvester", "--env-arg", "colour=red"), "colour")
    assert_clean_error(pbr("run", FIG26, "--env", "karel-harvester", "--env-arg", "size"), "key=value")


def test_fmt_check_and_rewrite(tmp_path):
    p = tmp_path / "a.pbr"
    messy = "while(frontIsClear()){move();};  // go\n"
    p.write_text(messy)
    r = pbr("fmt", "--check", tmp_path)
    assert r.returncode == 1 and "would reformat" in r.stdout and p.read_text() == messy
    assert pbr("fmt", tmp_path).returncode == 0
    assert p.read_text() == "while (frontIsClear()) {\n    move();\n}  // go\n"
    assert pbr("fmt", "--check", p).returncode == 0
    r = pbr("fmt", "-", stdin="move();move();")
    assert r.stdout == "move();\nmove();\n"


def test_fmt_annotate_infers_conditions(tmp_path):
    p = tmp_path / "fc.pbr"
    p.write_text(FIG26.read_text())
    assert_clean_error(pbr("fmt", "--annotate", p), "--env")
    r = pbr("fmt", "--annotate", "--env", "karel-fourcorners", "--seeds", "3", p)
    assert r.returncode == 0, r.stderr
    text = p.read_text()
    assert "@pre {" in text and "@post {" in text
    assert "@pre { !frontIsClear()" in text  # put(marker) runs only where the front is blocked


def test_envs_list_and_show():
    r = pbr("envs")
    assert r.returncode == 0 and "karel-doorkey" in r.stdout and "karel-stairclimber" in r.stdout
    r = pbr("envs", "--show", "karel-harvester")
    assert r.returncode == 0
    assert "predicate present(Marker);" in r.stdout and "skill pickUp(Marker);" in r.stdout
    from pbrlang.lang.parser import parse

    parse(r.stdout)  # the signature is .pbr syntax


def test_imports_stay_in_the_library(tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "skills.pbr").write_text("def sweep(o) {\n    while (present(o)) {\n        pickUp(o);\n        move();\n    }\n}\n")
    prog = tmp_path / "main.pbr"
    prog.write_text('import "skills";\nsweep(marker);\n')
    r = pbr("run", prog, "--env", "karel-harvester", "--seeds", "2", "--lib", lib, "--json")
    assert r.returncode == 0, r.stderr and json.loads(r.stdout)["mean_reward"] > 0
    outside = tmp_path / "escape.pbr"
    outside.write_text('import "../main";\nmove();\n')
    assert_clean_error(pbr("run", outside, "--env", "karel-harvester", "--lib", lib), "1:1", "leaves the library directory")
    missing = tmp_path / "missing.pbr"
    missing.write_text('import "nothere";\nmove();\n')
    assert_clean_error(pbr("check", missing, "--lib", lib), "no library file 'nothere'")
