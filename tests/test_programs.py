"""The shipped Karel programs (programs/karel/) and the paper's figure programs.

(a) every ``programs/karel/<task>.pbr`` solves its task: mean reward exactly 1.0
    and 100% success over seeds 0..999 with the default env args;
(b) the paper's figure programs give the rewards documented in
    programs/karel/README.md (Fig. 30 is not a Harvester solution: 1/36);
(c) the size=100 generalization results recorded there (fewer seeds: slow tasks).

The copies under programs/karel/paper/ must be the figures of tests/data/paper/
(same AST), and every shipped program must be in canonical ``pbrlang fmt`` layout.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pbrlang.domains.base import BadEnvArg, make
from pbrlang.lang import ast as A
from pbrlang.lang.check import check
from pbrlang.lang.loader import load
from pbrlang.lang.parser import parse, read_source
from pbrlang.lang.printer import print_cond, print_program
from pbrlang.runtime.evaluate import SerialEvaluator
from pbrlang.synth.task import load_task

ROOT = Path(__file__).resolve().parent.parent
PROGRAMS = ROOT / "programs" / "karel"
PAPER_COPIES = PROGRAMS / "paper"
PAPER_DATA = ROOT / "tests" / "data" / "paper"

TASKS = ("stairclimber", "fourcorners", "topoff", "maze", "cleanhouse", "harvester", "doorkey")
RESIZABLE = ("stairclimber", "fourcorners", "topoff", "maze", "harvester")
FIXED_MAP = ("cleanhouse", "doorkey")

# figure file -> (task, mean reward over seeds 0..999 at the default size)
PAPER_FIGURES = {
    "fig25_stairclimber.pbr": ("stairclimber", 1.0),
    "fig26_fourcorners.pbr": ("fourcorners", 1.0),
    "fig27_topoff.pbr": ("topoff", 1.0),
    "fig04b_cleanhouse.pbr": ("cleanhouse", 1.0),
    "fig28_maze.pbr": ("maze", 1.0),
    "fig30_harvester.pbr": ("harvester", 1 / 36),  # picks 1 of the 36 markers
}

# size=100: (program, task, seeds, reward every episode gets)
SIZE_100 = [
    (PROGRAMS / "stairclimber.pbr", "stairclimber", 1000, 1.0),
    (PROGRAMS / "fourcorners.pbr", "fourcorners", 1000, 1.0),
    (PROGRAMS / "topoff.pbr", "topoff", 1000, 1.0),
    (PROGRAMS / "maze.pbr", "maze", 200, 1.0),  # about 13 ms an episode
    (PROGRAMS / "harvester.pbr", "harvester", 50, 1.0),  # 19401 skill calls an episode
    (PAPER_COPIES / "fig30_harvester.pbr", "harvester", 50, 1 / (98 * 98)),  # still one marker
]


def evaluate(path: Path, task: str, seeds, **env_args):
    domain = make(f"karel-{task}", **env_args)
    loaded = load(path)
    check(loaded.program, domain.signature, imported=loaded.imported, file=loaded.file, source=loaded.source)
    return SerialEvaluator().evaluate(loaded.linked(), domain, seeds)


# -- (a) the shipped programs solve their tasks --------------------------------------


@pytest.mark.parametrize("task", TASKS)
def test_program_solves_task(task):
    ev = evaluate(PROGRAMS / f"{task}.pbr", task, range(1000))
    assert len(ev.episodes) == 1000
    assert ev.mean_reward == 1.0
    assert ev.success_rate == 1.0
    assert ev.budget_stops == 0
    assert all(e.reward == 1.0 for e in ev.episodes)


def test_every_task_has_a_program():
    shipped = {p.stem for p in PROGRAMS.glob("*.pbr")}
    assert shipped == set(TASKS)


# -- (a') completions of a task file's sketch, in the synthesizer's own DSL ----------------

COMPLETIONS = PROGRAMS / "sketch-completions"


def completes(sketch: tuple, body: tuple) -> bool:
    """``body`` is ``sketch`` with each ``??C`` replaced by loop-free, single-literal code."""

    def block(stmts) -> bool:
        for s in stmts:
            if isinstance(s, A.While) or isinstance(s, A.Hole):
                return False
            if isinstance(s, A.If) and not (literal(s.cond) and block(s.then) and block(s.orelse)):
                return False
        return True

    def literal(c) -> bool:
        return isinstance(c, A.Pred) or (isinstance(c, A.Not) and isinstance(c.arg, A.Pred))

    if not sketch:
        return not body
    head, rest = sketch[0], sketch[1:]
    if isinstance(head, A.Hole):
        return any(block(body[:k]) and completes(rest, body[k:]) for k in range(len(body) + 1))
    return (
        bool(body)
        and isinstance(head, A.While)
        and isinstance(body[0], A.While)
        and print_cond(head.cond) == print_cond(body[0].cond)
        and completes(head.body, body[0].body)
        and completes(rest, body[1:])
    )


def test_completions_complete_their_task_sketch_and_solve_the_task():
    shipped = sorted(COMPLETIONS.glob("*.pbr"))
    assert [p.stem for p in shipped] == ["doorkey"]
    for path in shipped:
        task = load_task(ROOT / "tasks" / "karel" / f"{path.stem}.toml")
        sketch = parse(task.sketch).body
        assert completes(sketch, parse(read_source(path), str(path)).body)
        ev = evaluate(path, path.stem, range(1000))
        assert ev.mean_reward == 1.0 and ev.success_rate == 1.0 and ev.budget_stops == 0


def test_completes_rejects_other_shapes():
    sketch = parse("while (not present(marker)) { ??C } ??C").body
    assert completes(sketch, parse("while (not present(marker)) { move(); } turnLeft();").body)
    assert not completes(sketch, parse("while (frontIsClear()) { move(); }").body)
    assert not completes(sketch, parse("move(); while (not present(marker)) { move(); }").body)
    assert not completes(sketch, parse("while (not present(marker)) { while (frontIsClear()) { move(); } }").body)
    assert not completes(sketch, parse("while (not present(marker)) { if (frontIsClear() and leftIsClear()) { move(); } }").body)


# -- (b) the paper's figure programs ---------------------------------------------------


@pytest.mark.parametrize("fig", sorted(PAPER_FIGURES))
def test_paper_figure_reward(fig):
    task, expected = PAPER_FIGURES[fig]
    ev = evaluate(PAPER_DATA / fig, task, range(1000))
    assert all(e.reward == expected for e in ev.episodes)
    assert ev.mean_reward == pytest.approx(expected, abs=1e-12)
    assert ev.success_rate == (1.0 if expected == 1.0 else 0.0)


def test_fig30_stops_after_three_skill_calls():
    ev = evaluate(PAPER_DATA / "fig30_harvester.pbr", "harvester", range(1000))
    assert {e.steps for e in ev.episodes} == {3}
    assert ev.statuses == {"finished": 1000}


@pytest.mark.parametrize("fig", sorted(PAPER_FIGURES))
def test_paper_copy_is_the_figure(fig):
    # programs/karel/paper/ holds the figures as printed, only re-laid-out by fmt.
    assert load(PAPER_COPIES / fig).program == load(PAPER_DATA / fig).program


def test_paper_copies_are_exactly_the_figures():
    assert {p.name for p in PAPER_COPIES.glob("*.pbr")} == set(PAPER_FIGURES)


# -- (c) generalization to 100x100 ----------------------------------------------------


@pytest.mark.parametrize(
    "path,task,n,expected", SIZE_100, ids=[f"{p.parent.name}/{p.stem}" for p, *_ in SIZE_100]
)
def test_size_100(path, task, n, expected):
    ev = evaluate(path, task, range(n), size=100)
    assert all(e.reward == pytest.approx(expected, abs=1e-12) for e in ev.episodes)
    assert ev.budget_stops == 0
    assert ev.success_rate == (1.0 if expected == 1.0 else 0.0)


@pytest.mark.parametrize("task", FIXED_MAP)
def test_fixed_maps_reject_size_100(task):
    with pytest.raises(BadEnvArg):
        make(f"karel-{task}", size=100)


# -- layout ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "path", sorted(PROGRAMS.rglob("*.pbr")), ids=lambda p: str(p.relative_to(PROGRAMS))
)
def test_canonical_layout(path):
    source = read_source(path)
    assert print_program(parse(source, str(path))) == source, f"run: pbrlang fmt {path}"
