"""Library procedures as actions: a lifted program is called by a synthesized one (§4.3)."""

import json
from pathlib import Path

import pytest

from pbrlang.domains.base import make
from pbrlang.lang.loader import load
from pbrlang.synth import driver
from pbrlang.synth.lift import lift, write_procedure
from pbrlang.synth.program import Act, Program, While
from pbrlang.synth.rules import reduce, run_plain
from pbrlang.synth.task import load_task
from tests.cli.test_cli import pbr

PROGRAMS = Path(__file__).parents[2] / "programs" / "karel"


@pytest.fixture
def task_dir(tmp_path):
    domain = make("karel-cleanhouse")
    write_procedure(lift(load(PROGRAMS / "cleanhouse.pbr").program, "skill_1", domain.signature), tmp_path / "lib")
    (tmp_path / "t.toml").write_text(
        'env = "karel-cleanhouse"\nlibrary = "lib"\nsketch = "??C"\n'
        'actions = ["move", "turnLeft", "skill_1(marker)"]\noutput.eval_seeds = 30\noutput.dir = "out"\n')
    return tmp_path


def test_synthesizer_calls_a_library_procedure(task_dir):
    task = load_task(task_dir / "t.toml")
    domain = make(task.env)
    s = driver.synthesize(task, domain, task.sketch, 0, method="prog", workers=1)
    assert s.record["status"] == "solved" and s.record["eval_reward"] == 1.0
    assert s.program_text.startswith('import "skill_1";\n') and "skill_1(marker);" in s.program_text


def test_procedure_actions_count_their_steps_and_reduce_matches_plain(task_dir):
    task = load_task(task_dir / "t.toml")
    domain = make(task.env)
    cfg = driver.configure(task, domain, 0)
    from pbrlang.synth.complete import skill_table

    skills = skill_table(domain, cfg)
    prog = Program((Act("skill_1", ("marker",)),), 0)
    mask = (1 << len(domain.signature.ground_predicates())) - 1
    alpha = domain.abstraction()
    plain = run_plain(prog, domain.reset(5), skills, alpha, mask, 1000, 10_000)
    red = reduce(prog, domain.reset(5), skills, alpha, mask, 1000, 10_000)
    assert plain.reward == red.reward == 1.0 and plain.steps == red.steps > 50  # every inner skill call counts
    assert red.program.body[0].pre is not None  # annotated like any action (ACTION-HOARE)
    short = run_plain(prog, domain.reset(5), skills, alpha, mask, 20, 10_000)
    assert short.status.value == "horizon" and short.steps == 20  # the horizon holds inside the procedure
    loop = Program((While((0, True), (Act("skill_1", ("marker",)),)),), 0)
    assert run_plain(loop, domain.reset(5), skills, alpha, mask, 1000, 10_000).reward == 1.0


def test_synth_cli_writes_a_program_that_runs_with_its_library(task_dir):
    r = pbr("synth", task_dir / "t.toml", "--json", "--workers", "2")
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout)
    assert rec["eval_reward"] == 1.0
    out = task_dir / "out" / "t.pbr"
    run = pbr("run", out, "--lib", task_dir / "lib", "--env", "karel-cleanhouse", "--seeds", "10", "--json", "--no-episodes")
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["mean_reward"] == 1.0


def test_a_library_file_with_a_missing_import_is_left_out(tmp_path):
    from pbrlang.domains.base import make
    from pbrlang.synth.library import load_library

    files = {"a": "def a(o1: Marker) { move(); }\n", "b": 'import "a";\ndef b(o1: Marker) { a(o1); }\n',
             "c": 'import "gone";\ndef c(o1: Marker) { gone(o1); }\n', "d": 'import "c";\ndef d(o1: Marker) { c(o1); }\n',
             "e": 'import "a.pbr";\ndef e(o1: Marker) { a(o1); }\n'}  # an import as the loader also reads it
    for stem, text in files.items():
        (tmp_path / f"{stem}.pbr").write_text(text)
    lib = load_library(tmp_path, make("karel-fourcorners").signature)
    assert sorted(lib.procedures) == ["a", "b", "e"] and lib.broken == {"c": "gone", "d": "c"}
    (tmp_path / "gone.pbr").write_text("def gone(o1: Marker) { if (frontIsClear()) { while (frontIsClear()) { b(o1); } } }\n")
    lib = load_library(tmp_path, make("karel-fourcorners").signature)
    assert lib.callers("a") == {"a", "b", "e", "gone", "c", "d"} and lib.callers("d") == {"d"}


def test_bad_library(tmp_path):
    (tmp_path / "t.toml").write_text('env = "karel-cleanhouse"\nlibrary = "nolib"\nsketch = "??C"\n')
    r = pbr("synth", tmp_path / "t.toml")
    assert r.returncode == 2 and "no such library directory" in r.stderr
