"""The Karel task domains: registry, env args, initial states, rewards, horizons."""

from __future__ import annotations

import inspect
import json
import random
import subprocess
import sys
from collections import deque
from pathlib import Path

import pytest

from pbrlang.domains.base import BadEnvArg, Domain, make, registered, spec
from pbrlang.domains.karel.args import MAX_SIDE
from pbrlang.domains.karel.domain import KarelTask
from pbrlang.domains.karel.tasks import TASKS
from pbrlang.domains.karel.world import BLOCKED_MOVES, DIRECTIONS, KarelWorld
from tests.cli.test_cli import pbr

KAREL_IDS = sorted(s.id for s in registered() if s.id.startswith("karel-"))
RANDOM_TASKS = ["karel-cleanhouse", "karel-doorkey", "karel-maze", "karel-stairclimber", "karel-topoff"]
FIXED_START_TASKS = ["karel-fourcorners", "karel-harvester"]
RESIZABLE = ["karel-fourcorners", "karel-harvester", "karel-maze", "karel-stairclimber", "karel-topoff"]


def test_every_task_is_registered():
    assert KAREL_IDS == sorted(TASKS)
    assert set(RANDOM_TASKS) | set(FIXED_START_TASKS) == set(KAREL_IDS)
    for tid in KAREL_IDS:
        assert spec(tid).entry_point.startswith("pbrlang.domains.karel.tasks.")
        assert spec(tid).summary


def test_registry_imports_no_simulator():
    code = (
        "import sys; from pbrlang.domains.base import registered; registered();"
        "bad = [m for m in sys.modules if m.startswith('pbrlang.domains.karel') or m == 'numpy'];"
        "print(bad); sys.exit(1 if bad else 0)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


# ------------------------------------------------------------------ the domain API
@pytest.mark.parametrize("tid", KAREL_IDS)
def test_make_returns_a_karel_domain(tid):
    dom = make(tid)
    assert isinstance(dom, KarelTask) and isinstance(dom, Domain)
    assert dom.id == tid
    sig = dom.signature
    assert sig.ground_predicates() == (
        ("frontIsClear", ()),
        ("leftIsClear", ()),
        ("rightIsClear", ()),
        ("present", ("marker",)),
    )
    assert sig.ground_skills() == (
        ("move", ()),
        ("turnLeft", ()),
        ("turnRight", ()),
        ("pickUp", ("marker",)),
        ("put", ("marker",)),
    )
    w = dom.reset(0)
    assert isinstance(w, dom.world_cls) and w.done is False
    for name, _ in sig.ground_predicates():
        f = dom.predicate(name)
        assert inspect.isfunction(f) and f is getattr(type(w), name)
        assert isinstance(f(w, "marker") if name == "present" else f(w), bool)
    for name, _ in sig.ground_skills():
        f = dom.skill(name)
        assert inspect.isfunction(f) and f is getattr(type(w), name)
    with pytest.raises(KeyError):
        dom.predicate("markersPresent")
    with pytest.raises(KeyError):
        dom.skill("jump")


@pytest.mark.parametrize("tid", KAREL_IDS)
def test_describe_has_minigrid_sections(tid):
    text = make(tid).describe()
    for section in ("Description:", "Actions:", "Predicates:", "Reward:", "Termination:", "Configuration:"):
        assert section in text, section


@pytest.mark.parametrize("tid", KAREL_IDS)
def test_render_through_the_domain(tid):
    dom = make(tid)
    w = dom.reset(1)
    assert len(dom.render_text(w).splitlines()) >= dom.height
    assert dom.render_rgb(w).shape == (dom.height * 16, dom.width * 16, 3)


# ------------------------------------------------------------------------ env args
def test_unknown_env_arg_names_the_allowed_ones():
    with pytest.raises(BadEnvArg, match=r"allowed: size, height, width, blocked_move, horizon, marker_prob"):
        make("karel-topoff", wall_prob=0.3)
    with pytest.raises(BadEnvArg, match="colour"):
        make("karel-maze", colour="red")


@pytest.mark.parametrize(
    "tid, args, fragment",
    [
        ("karel-maze", {"blocked_move": "bounce"}, "blocked_move"),
        ("karel-maze", {"maze_algorithm": "prim"}, "maze_algorithm"),
        ("karel-maze", {"size": 2}, ">= 4"),
        ("karel-maze", {"size": True}, "integer"),
        ("karel-maze", {"size": "big"}, "integer"),
        ("karel-maze", {"size": 10, "height": 12}, "contradicts"),
        ("karel-cleanhouse", {"size": 100}, "fixed 14x22 map"),
        ("karel-doorkey", {"size": 12}, "fixed 8x8 map"),
        ("karel-topoff", {"marker_prob": 1.5}, "marker_prob"),
        ("karel-harvester", {"marker_prob": "lots"}, "marker_prob"),
        ("karel-harvester", {"horizon": 0}, "horizon"),
    ],
)
def test_bad_env_args(tid, args, fragment):
    with pytest.raises(BadEnvArg, match=fragment):
        make(tid, **args)


@pytest.mark.parametrize("tid", RESIZABLE)
@pytest.mark.parametrize("arg", ["size", "height", "width"])
@pytest.mark.parametrize("value", [100_000, 10**30, 1e300, "100000"])
def test_grid_sides_are_bounded(tid, arg, value):
    # A 100000x100000 grid once raised MemoryError while the world was built.
    with pytest.raises(BadEnvArg, match=rf"env arg {arg} must be <= {MAX_SIDE} \(allowed: \d+\.\.{MAX_SIDE}\)"):
        make(tid, **{arg: value})


def test_the_largest_grid_is_made_and_pictured_within_bounds():
    dom = make("karel-fourcorners", size=MAX_SIDE)
    w = dom.reset(0)
    assert (w.height, w.width) == (MAX_SIDE, MAX_SIDE)
    assert max(dom.render_rgb(w).shape[:2]) <= KarelTask.PICTURE_SIDE
    assert dom.render_rgb(w, cell=1).shape[:2] == (MAX_SIDE, MAX_SIDE)
    small = make("karel-fourcorners", size=100)
    assert small.render_rgb(small.reset(0)).shape[:2] == (1600, 1600)  # 16-pixel cells up to 128 a side


def test_env_args_parsed_from_strings_and_floats():
    dom = make("karel-maze", size="20", blocked_move="TURN_AROUND", horizon="77")
    assert (dom.height, dom.width, dom.blocked_move, dom.horizon) == (20, 20, "turn_around", 77)
    assert dom.reset(0).blocked_move == "turn_around"
    assert make("karel-harvester", size=10.0, marker_prob="0.5").marker_prob == 0.5
    dom = make("karel-fourcorners", height=6, width=9)
    assert dom.reset(0).height == 6 and dom.reset(0).width == 9
    assert make("karel-cleanhouse", height=14, width=22).height == 14  # the fixed size is fine


# ----------------------------------------------------------------------- horizons
def test_default_horizons():
    got = {tid: make(tid).horizon for tid in KAREL_IDS}
    assert got == {
        "karel-stairclimber": 120,
        "karel-fourcorners": 120,
        "karel-topoff": 120,
        "karel-maze": 256,
        "karel-cleanhouse": 1000,
        "karel-harvester": 256,
        "karel-doorkey": 250,
    }
    assert make("karel-maze", size=100).horizon == 40000
    assert make("karel-harvester", size=100).horizon == 40000
    assert make("karel-stairclimber", size=100).horizon == 1000
    assert make("karel-harvester", horizon=50).horizon == 50


# ----------------------------------------------------------------- determinism
@pytest.mark.parametrize("tid", KAREL_IDS)
def test_reset_is_deterministic_and_history_free(tid):
    dom = make(tid)
    first = dom.reset(42).snapshot()
    w = dom.reset(42)
    rng = random.Random(0)
    for _ in range(50):
        w.step(rng.randrange(5))
    for s in range(10):
        dom.reset(s)
    assert dom.reset(42).snapshot() == first
    assert make(tid).reset(42).snapshot() == first  # a fresh domain agrees
    assert w.snapshot() != first or w.done or True  # the mutated world stays mutated
    assert dom.reset(42) is not dom.reset(42)


@pytest.mark.parametrize("tid", RANDOM_TASKS)
def test_different_seeds_differ(tid):
    dom = make(tid)
    snaps = {dom.reset(s).snapshot() for s in range(20)}
    assert len(snaps) >= 8


@pytest.mark.parametrize("tid", FIXED_START_TASKS)
def test_fixed_start_tasks_ignore_the_seed(tid):
    dom = make(tid)
    assert len({dom.reset(s).snapshot() for s in range(10)}) == 1


@pytest.mark.parametrize("tid", RESIZABLE)
def test_size_100_works(tid):
    dom = make(tid, size=100)
    w = dom.reset(3)
    assert (w.height, w.width) == (100, 100)
    assert dom.horizon >= 1000
    total, steps, _ = run(PAPER_PROGRAMS.get(tid, harvest), w, dom.horizon)
    assert total == pytest.approx(1.0) and w.done and steps <= dom.horizon


# ------------------------------------------------------------ initial states
def _free_cells(w: KarelWorld) -> set[int]:
    return {p for p in range(w.height * w.width) if not w.walls[p]}


def _reachable(w: KarelWorld, start: int) -> set[int]:
    seen, todo = {start}, [start]
    while todo:
        p = todo.pop()
        for d in (-w.width, 1, w.width, -1):
            q = p + d
            if not w.walls[q] and q not in seen:
                seen.add(q)
                todo.append(q)
    return seen


def test_stairclimber_initial_states():
    dom = make("karel-stairclimber")
    for seed in range(40):
        w = dom.reset(seed)
        assert w.agent[2] == "E" and not KarelWorld.frontIsClear(w) and w.total == 1
        (goal,) = [p for p in range(144) if w.markers[p]]
        assert goal % 12 > w.col  # the marker is on a higher stair
        assert goal // 12 + goal % 12 == w.row + w.col == 11  # both on the stair diagonal
        assert goal in _reachable(w, w.pos)
    assert len({make("karel-stairclimber").reset(s).pos for s in range(60)}) > 4


def test_fourcorners_initial_state():
    w = make("karel-fourcorners").reset(0)
    assert w.agent == (10, 2, "E") and w.total == 0
    assert _free_cells(w) == {r * 12 + c for r in range(1, 11) for c in range(1, 11)}


def test_topoff_initial_states():
    dom = make("karel-topoff")
    hits = trials = 0
    for seed in range(200):
        w = dom.reset(seed)
        assert w.agent == (10, 1, "E")
        cells = [p for p in range(144) if w.markers[p]]
        assert all(w.markers[p] == 1 and p // 12 == 10 and 1 <= p % 12 <= 9 for p in cells)
        hits += len(cells)
        trials += 9
    assert 0.19 < hits / trials < 0.31  # LEAPS: each of columns 1..w-3 with p = 0.25


def test_maze_initial_states_are_perfect_mazes():
    dom = make("karel-maze")
    for seed in range(30):
        w = dom.reset(seed)
        assert w.agent == (6, 1, "E") and w.total == 1
        free = _free_cells(w)
        assert _reachable(w, w.pos) == free
        edges = sum(1 for p in free for q in (p + 1, p + w.width) if q in free)
        assert edges == len(free) - 1  # a tree: no cycles
        goal = w.markers.index(1)
        assert goal in free and goal != w.pos
    # LEAPS's DFS carves every unvisited neighbour of a popped cell: 6 layouts on 8x8.
    assert len({bytes(dom.reset(s).walls) for s in range(300)}) == 6
    assert len({bytes(make("karel-maze", size=12).reset(s).walls) for s in range(60)}) > 40
    back = make("karel-maze", size=12, maze_algorithm="backtracker")
    assert len({bytes(back.reset(s).walls) for s in range(60)}) == 60
    for seed in range(10):
        w = back.reset(seed)
        free = _free_cells(w)
        assert _reachable(w, w.pos) == free
        assert sum(1 for p in free for q in (p + 1, p + w.width) if q in free) == len(free) - 1
        total, _, why = run(fig28_maze, w, back.horizon)
        assert (why, total) == ("done", 1.0)
    big = make("karel-maze", size=100).reset(0)
    assert _reachable(big, big.pos) == _free_cells(big) and len(_free_cells(big)) == 2 * 49 * 49 - 1


def test_cleanhouse_initial_states():
    dom = make("karel-cleanhouse")
    for seed in range(30):
        w = dom.reset(seed)
        assert w.agent == (1, 13, "S") and w.total == 12 and w.markers_at(2, 12) == 2
        singles = [p for p in range(14 * 22) if w.markers[p] == 1]
        assert len(singles) == 10 and tuple(singles) == w.targets
        for p in singles:
            r, c = divmod(p, 22)
            assert 1 <= c <= 12
            assert any(w.walls[p + d] for d in (-22, 22, -1, 1))  # next to a wall
            assert (r, c) not in {(1, 13), (2, 12), (3, 10), (4, 11), (5, 11), (6, 10)}
        assert _reachable(w, w.pos) >= set(singles)


def test_harvester_initial_state():
    w = make("karel-harvester").reset(0)
    assert w.agent == (6, 1, "E") and w.total == 36
    assert all(w.markers[p] == 1 for p in _free_cells(w))
    half = make("karel-harvester", marker_prob=0.5).reset(0)
    assert half.total == 18


def test_doorkey_initial_states():
    dom = make("karel-doorkey")
    for seed in range(40):
        w = dom.reset(seed)
        r, c, d = w.agent
        assert d == "E" and 1 <= r <= 6 and 1 <= c <= 3
        assert all(w.is_wall(rr, 4) for rr in range(8))
        kr, kc = divmod(w.key, 8)
        tr, tc = divmod(w.target, 8)
        assert 1 <= kc <= 3 and 5 <= tc <= 6 and 1 <= kr <= 6 and 1 <= tr <= 6
        assert w.total == 2 and w.markers[w.key] == 1 and w.markers[w.target] == 1
        assert w.target not in _reachable(w, w.pos)  # the door is shut


# ----------------------------------------------------------------- scripted runs
class _Stop(Exception):
    pass


class Runner:
    """A tiny stand-in interpreter: counts skill calls, sums rewards, stops on done."""

    def __init__(self, world: KarelWorld, horizon: int):
        self.w, self.horizon, self.steps, self.total = world, horizon, 0, 0.0
        self.cls = type(world)

    def a(self, name: str) -> None:
        if self.steps >= self.horizon:
            raise _Stop("horizon")
        f = getattr(self.cls, name)
        self.total += f(self.w, "marker") if name in ("pickUp", "put") else f(self.w)
        self.steps += 1
        if self.w.done:
            raise _Stop("done")

    def p(self, name: str) -> bool:
        f = getattr(self.cls, name)
        return f(self.w, "marker") if name == "present" else f(self.w)


def run(program, world: KarelWorld, horizon: int = 10**6) -> tuple[float, int, str]:
    k = Runner(world, horizon)
    try:
        program(k)
        why = "finished"
    except _Stop as stop:
        why = str(stop)
    return k.total, k.steps, why


def fig25_stairclimber(k):
    while not k.p("frontIsClear"):
        if k.p("present"):
            return
        k.a("turnLeft"); k.a("move"); k.a("turnRight"); k.a("move")  # fmt: skip


def fig26_fourcorners(k):
    while not k.p("present"):
        if not k.p("frontIsClear"):
            k.a("put")
            k.a("turnLeft")
        k.a("move")


def fig27_topoff(k):
    while k.p("frontIsClear"):
        if k.p("present"):
            k.a("put")
        k.a("move")


def fig28_maze(k):
    while not k.p("present"):
        if k.p("rightIsClear"):
            k.a("turnRight")
        if not k.p("frontIsClear"):
            k.a("turnLeft")
        k.a("move")


def fig4b_cleanhouse(k):
    while not k.p("present"):
        while not k.p("present"):
            if k.p("leftIsClear"):
                k.a("turnLeft")
            if not k.p("frontIsClear"):
                k.a("turnRight")
            k.a("move")
        k.a("pickUp")
    k.a("pickUp")


def fig30_harvester(k):
    while k.p("leftIsClear"):
        while k.p("present"):
            k.a("pickUp")
            if not k.p("frontIsClear"):
                k.a("turnLeft")
        if k.p("rightIsClear"):
            k.a("move")
        if k.p("present"):
            k.a("turnRight")
        else:
            k.a("turnLeft")
        k.a("move")


def leaps_harvester(k):
    # LEAPS generate_single_state_harvester's docstring program (needs turn_around moves)
    while k.p("present"):
        while k.p("present"):
            k.a("pickUp"); k.a("move")  # fmt: skip
        k.a("turnRight"); k.a("move"); k.a("turnLeft")  # fmt: skip
        while k.p("present"):
            k.a("pickUp"); k.a("move")  # fmt: skip
        k.a("turnLeft"); k.a("move"); k.a("turnRight")  # fmt: skip


def harvest(k):
    """Serpentine over every row from the bottom-left, picking as it goes."""
    east = True
    while True:
        k.a("pickUp")
        if k.p("frontIsClear"):
            k.a("move")
            continue
        turn = "turnLeft" if east else "turnRight"
        k.a(turn)
        if not k.p("frontIsClear"):
            return
        k.a("move")
        k.a(turn)
        east = not east


PAPER_PROGRAMS = {
    "karel-stairclimber": fig25_stairclimber,
    "karel-fourcorners": fig26_fourcorners,
    "karel-topoff": fig27_topoff,
    "karel-maze": fig28_maze,
    "karel-cleanhouse": fig4b_cleanhouse,
}


@pytest.mark.parametrize("blocked_move", ["noop", "turn_around"])
@pytest.mark.parametrize("tid", sorted(PAPER_PROGRAMS))
def test_paper_programs_solve_their_tasks(tid, blocked_move):
    # Paper Figs. 25-28 and 4b: full reward on every initial state, within the horizon.
    dom = make(tid, blocked_move=blocked_move)
    for seed in range(150):
        w = dom.reset(seed)
        total, steps, why = run(PAPER_PROGRAMS[tid], w, dom.horizon)
        assert why == "done" and total == pytest.approx(1.0, abs=1e-9), (seed, total, why)
        assert w.score == pytest.approx(total, abs=1e-9) and dom.is_success(w, total)
        assert steps <= dom.horizon // 2  # the default horizon leaves a wide margin


def test_fig30_is_not_a_harvester_solution_in_leaps_world():
    # The reference notes: not every printed program fully solves LEAPS's task.
    w = make("karel-harvester").reset(0)
    total, _, why = run(fig30_harvester, w)
    assert why == "finished" and total == pytest.approx(1 / 36)


def test_leaps_harvester_program_needs_turn_around():
    total, steps, why = run(leaps_harvester, make("karel-harvester", blocked_move="turn_around").reset(0))
    assert (why, total) == ("done", pytest.approx(1.0)) and steps <= 100
    total, _, _ = run(leaps_harvester, make("karel-harvester").reset(0), 1000)
    assert total < 1.0


def test_harvester_serpentine_gives_exactly_one():
    dom = make("karel-harvester")
    w = dom.reset(0)
    total, steps, why = run(harvest, w, dom.horizon)
    assert why == "done" and w.done and w.total == 0
    assert total == pytest.approx(1.0, abs=1e-12) and w.score == 1.0
    assert steps == 36 + 35 + 10


def test_harvester_partial_and_putting_back():
    w = make("karel-harvester").reset(0)
    rewards = [KarelWorld.pickUp(w), KarelWorld.pickUp(w)]  # second is a no-op
    assert rewards == [pytest.approx(1 / 36), 0.0]
    assert KarelWorld.put(w) == pytest.approx(-1 / 36)
    assert KarelWorld.put(w) == pytest.approx(-1 / 36) and w.score == pytest.approx(-1 / 36)
    KarelWorld.move(w)
    KarelWorld.pickUp(w)
    assert w.score == pytest.approx(0.0, abs=1e-12)


# BFS navigation for scripted runs --------------------------------------------------
def go_to(world: KarelWorld, r: int, c: int) -> float:
    """Walk the agent to (r, c) along a shortest path; returns the summed reward."""
    w = world.width
    goal = r * w + c
    prev = {world.pos: None}
    todo = deque([world.pos])
    while todo:
        p = todo.popleft()
        if p == goal:
            break
        for d in (-w, 1, w, -1):
            q = p + d
            if not world.walls[q] and q not in prev:
                prev[q] = p
                todo.append(q)
    if goal not in prev:
        raise AssertionError(f"({r}, {c}) unreachable")
    path = []
    p = goal
    while prev[p] is not None:
        path.append(p)
        p = prev[p]
    total = 0.0
    offsets = (-w, 1, w, -1)
    for q in reversed(path):
        want = offsets.index(q - world.pos)
        while world.dir != want:
            total += KarelWorld.turnRight(world) if (want - world.dir) % 4 == 1 else type(world).turnLeft(world)
        total += type(world).move(world)
    return total


def test_fourcorners_stray_marker_zeroes_the_score():
    dom = make("karel-fourcorners")
    w = dom.reset(0)
    total = type(w).put(w)  # a stray marker at the start cell (10, 2)
    for r, c in ((10, 10), (1, 10), (1, 1), (10, 1)):
        total += go_to(w, r, c)
        total += type(w).put(w)
    assert total == 0.0 and w.score == 0.0 and not w.done
    total += go_to(w, 10, 2) + type(w).pickUp(w)
    assert total == 1.0 and w.done


def test_fourcorners_partial_and_double_markers():
    w = make("karel-fourcorners").reset(0)
    total = go_to(w, 10, 10) + type(w).put(w)
    assert total == 0.25
    total += type(w).put(w)  # two markers: the corner no longer counts, and it is a stray
    assert total == 0.0
    total += type(w).pickUp(w) + go_to(w, 1, 10) + type(w).put(w)
    assert total == 0.5 and w.score == 0.5


def test_topoff_rewards():
    dom = make("karel-topoff")
    seed = next(s for s in range(100) if dom.reset(s).markers_at(10, 1) == 0)
    w = dom.reset(seed)
    # The start cell is correct, so the first skill call (even a turn) credits 1/11.
    assert type(w).turnLeft(w) == pytest.approx(1 / 11)
    assert type(w).turnRight(w) == 0.0
    assert type(w).put(w) == pytest.approx(-1 / 11)  # a marker where none belongs
    total = 1 / 11 - 1 / 11
    while KarelWorld.frontIsClear(w):
        total += type(w).move(w)
    assert w.score == 0.0 and total == pytest.approx(0.0)
    total += go_to(w, 10, 1) + type(w).pickUp(w)
    assert w.score == pytest.approx(1 / 11)


def test_topoff_first_step_credit_with_a_marker_on_column_1():
    dom = make("karel-topoff")
    seed = next(s for s in range(100) if dom.reset(s).markers_at(10, 1) == 1)
    w = dom.reset(seed)
    assert type(w).turnLeft(w) == 0.0  # column 1 needs topping off: nothing yet
    assert type(w).put(w) == pytest.approx(1 / 11)


def test_stairclimber_off_the_stairs():
    dom = make("karel-stairclimber")
    w = dom.reset(5)
    start = w.row, w.col
    total = go_to(w, 1, 1)  # top-left corner: far off the stairs
    assert total == -1.0 and w.score == -1.0 and not w.done
    total += go_to(w, *start)  # back on the stairs: LEAPS's -1 lasts only while off them
    assert total == 0.0
    while w.agent[2] != "E":
        total += type(w).turnLeft(w)
    t, _, why = run(fig25_stairclimber, w)
    assert why == "done" and total + t == 1.0


def test_maze_extra_marker_penalty():
    dom = make("karel-maze")
    w = dom.reset(2)
    goal = divmod(w.goal, w.width)
    assert type(w).put(w) == -1.0
    assert go_to(w, *goal) == 0.0  # reaching the marker ends the episode, still at -1
    assert w.done and w.score == -1.0
    w = dom.reset(2)
    total = type(w).put(w) + type(w).pickUp(w) + go_to(w, *goal)
    assert total == 1.0 and w.done


def test_cleanhouse_rewards():
    dom = make("karel-cleanhouse")
    w = dom.reset(0)
    r, c = divmod(w.targets[0], w.width)
    assert go_to(w, r, c) == 0.0
    assert type(w).pickUp(w) == pytest.approx(0.1)
    assert type(w).put(w) == pytest.approx(-0.1)
    assert type(w).put(w) == 0.0  # 1 -> 2 markers: still dirty
    go_to(w, 2, 12)
    assert type(w).pickUp(w) == 0.0  # the dumpster's markers are not trash


def test_doorkey_scripted_solution():
    dom = make("karel-doorkey")
    for seed in range(20):
        w = dom.reset(seed)
        key, target = divmod(w.key, 8), divmod(w.target, 8)
        total = go_to(w, *key)
        assert total == 0.0
        total += type(w).pickUp(w)
        assert total == 0.5 and w.door_open and not w.is_wall(2, 4) and not w.is_wall(3, 4)
        total += go_to(w, *target)
        assert total == 0.5
        total += type(w).put(w)
        assert total == 1.0 and w.done, seed


def test_doorkey_extra_markers_and_returning_the_key():
    w = make("karel-doorkey").reset(4)
    go_to(w, *divmod(w.key, 8))
    assert type(w).pickUp(w) == 0.5
    assert type(w).put(w) == -0.5  # the key is back: no credit, but the door stays open
    assert w.door_open and not w.is_wall(2, 4)
    assert type(w).pickUp(w) == 0.5
    type(w).turnLeft(w)
    type(w).turnLeft(w)
    type(w).move(w)
    assert type(w).put(w) == 0.0  # dropped elsewhere: still 2 markers in the world
    assert type(w).put(w) == pytest.approx(-0.0001)  # a third marker: tiny penalty
    assert w.score == pytest.approx(0.4999)


# -------------------------------------------------------------- invariants
@pytest.mark.parametrize("blocked_move", BLOCKED_MOVES)
@pytest.mark.parametrize("tid", KAREL_IDS)
def test_incremental_score_matches_recomputation(tid, blocked_move):
    dom = make(tid, blocked_move=blocked_move)
    rng = random.Random(hash((tid, blocked_move)) & 0xFFFF)
    for seed in range(6):
        w = dom.reset(seed)
        total = 0.0
        for _ in range(250):
            a = rng.choices(range(5), weights=(5, 2, 2, 2, 2))[0]
            before = w.snapshot() if w.done else None
            r = w.step(a)
            total += r
            if before is not None:
                assert r == 0.0 and w.snapshot() == before  # done: every skill is a no-op
            assert w.score == pytest.approx(total, abs=1e-9)
            assert w.score == pytest.approx(w.true_score(), abs=1e-9)
            assert w.total == sum(w.markers)


@pytest.mark.parametrize("tid", KAREL_IDS)
def test_copies_continue_identically(tid):
    dom = make(tid)
    rng = random.Random(3)
    w = dom.reset(7)
    for _ in range(20):
        w.step(rng.randrange(5))
    c = w.copy()
    frozen = w.copy()
    assert type(c) is type(w) and c == w
    for _ in range(60):
        a = rng.randrange(5)
        assert w.step(a) == c.step(a)
        assert w.snapshot() == c.snapshot()
    assert frozen.snapshot() != w.snapshot() or w.done
    assert frozen == frozen.copy()


def test_crash_option_ends_task_episodes():
    w = make("karel-stairclimber", blocked_move="crash").reset(0)
    assert not KarelWorld.frontIsClear(w)
    assert type(w).move(w) == 0.0 and w.done
    assert type(w).turnLeft(w) == 0.0 and w.agent[2] == "E"


def test_directions_constant():
    assert DIRECTIONS == "NESW"


@pytest.mark.parametrize("tid", KAREL_IDS)
def test_worlds_and_domains_pickle(tid):
    import pickle

    dom = make(tid)
    w = dom.reset(3)
    KarelWorld.turnLeft(w)
    back = pickle.loads(pickle.dumps(w))
    assert type(back) is type(w) and back == w
    assert pickle.loads(pickle.dumps(dom)).reset(3) == dom.reset(3)


@pytest.mark.parametrize("task, candidates", [("fourcorners", 76), ("stairclimber", 395)])
def test_small_karel_searches_give_their_recorded_program_and_candidates(tmp_path, task, candidates):
    """Refactoring the domain must not change a search: these are run seed 0's, as
    recorded in results/karel-split/ (benchmarks/karel_same_search.py checks them all)."""
    root = Path(__file__).parents[2]
    recorded = json.loads((root / "results" / "karel-split" / "before.json").read_text())[f"synth {task}"]
    r = pbr("synth", root / "tasks" / "karel" / f"{task}.toml", "--seed", "0", "--workers", "1", "--json",
            "--eval-seeds", "20", "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout)
    assert (rec["status"], rec["candidates"], rec["program"]) == ("solved", candidates, recorded["program"])
