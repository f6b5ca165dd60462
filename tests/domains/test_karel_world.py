"""KarelWorld: skills, predicates, blocked moves, marker limits, copies, maps, pictures."""

from __future__ import annotations

import random
from pathlib import Path

import numpy as np
import pytest

from pbrlang.domains.karel.maps import MapError, dump, load, parse
from pbrlang.domains.karel.render import AGENT, WALL, render_rgb, render_text
from pbrlang.domains.karel.world import BLOCKED_MOVES, MAX_MARKERS, KarelWorld

DATA = Path(__file__).resolve().parent.parent / "data" / "karel"

ROOM = """
    #####
    #...#
    #.>.#
    #...#
    #####
"""


def world(text: str = ROOM, blocked_move: str = "noop") -> KarelWorld:
    return load(text, blocked_move=blocked_move)


# ----------------------------------------------------------------------- skills
def test_move_and_turns_on_a_map():
    w = world()
    assert w.agent == (2, 2, "E")
    assert KarelWorld.move(w) == 0.0
    assert w.agent == (2, 3, "E")
    KarelWorld.turnLeft(w)
    assert w.agent == (2, 3, "N")
    KarelWorld.move(w)
    assert w.agent == (1, 3, "N")
    KarelWorld.turnLeft(w)
    KarelWorld.move(w)
    assert w.agent == (1, 2, "W")
    KarelWorld.turnRight(w)
    assert w.agent == (1, 2, "N")
    for _ in range(4):
        KarelWorld.turnRight(w)
    assert w.agent == (1, 2, "N")
    for expected in "WSEN":
        KarelWorld.turnLeft(w)
        assert w.agent[2] == expected


def test_put_and_pick_change_counts():
    w = world()
    p = w.pos
    assert not KarelWorld.present(w, "marker")
    assert KarelWorld.put(w, "marker") == 0.0
    assert w.markers[p] == 1 and w.total == 1
    assert KarelWorld.present(w, "marker")
    KarelWorld.put(w, "marker")
    KarelWorld.pickUp(w, "marker")
    assert w.markers[p] == 1 and w.total == 1
    KarelWorld.pickUp(w, "marker")
    assert w.markers[p] == 0 and w.total == 0
    assert not KarelWorld.present(w)


def test_marker_limits_are_noops():
    w = world()
    before = w.snapshot()
    assert KarelWorld.pickUp(w, "marker") == 0.0  # empty cell
    assert w.snapshot() == before
    for _ in range(MAX_MARKERS + 3):
        KarelWorld.put(w, "marker")
    assert w.markers[w.pos] == MAX_MARKERS == w.total
    assert dump(w).startswith("agent: 2 2 E\n")
    assert "X" in dump(w)


@pytest.mark.parametrize("bm", BLOCKED_MOVES)
def test_blocked_move_options(bm):
    w = world(blocked_move=bm)
    KarelWorld.move(w)  # (2, 3), wall ahead
    assert not KarelWorld.frontIsClear(w)
    assert KarelWorld.move(w) == 0.0
    r, c, d = w.agent
    assert (r, c) == (2, 3)
    if bm == "noop":
        assert d == "E" and not w.done
    elif bm == "turn_around":
        assert d == "W" and not w.done
        KarelWorld.move(w)
        assert w.agent == (2, 2, "W")
    else:
        assert d == "E" and w.done


@pytest.mark.parametrize("d, flipped", [("N", "S"), ("E", "W"), ("S", "N"), ("W", "E")])
def test_turn_around_in_every_direction(d, flipped):
    w = load("###\n#v#\n###\n".replace("v", {"N": "^", "E": ">", "S": "v", "W": "<"}[d]), "turn_around")
    KarelWorld.move(w)
    assert w.agent == (1, 1, flipped)


def test_done_world_ignores_every_skill():
    w = world(blocked_move="crash")
    KarelWorld.put(w, "marker")
    KarelWorld.move(w)
    KarelWorld.move(w)  # crash
    assert w.done
    before = w.snapshot()
    for name in KarelWorld.SKILL_NAMES:
        assert getattr(KarelWorld, name)(w) == 0.0
    assert w.snapshot() == before


def test_bad_blocked_move_rejected():
    with pytest.raises(ValueError, match="blocked_move"):
        world(blocked_move="bounce")


# ------------------------------------------------------------------- predicates
WALLS_AROUND = """
    #####
    ##.##
    #.>##
    #####
"""


@pytest.mark.parametrize(
    "d, front, left, right",
    [
        ("N", True, True, False),  # N open, W open, E wall
        ("E", False, True, False),  # E wall, N open, S wall
        ("S", False, False, True),  # S wall, E wall, W open
        ("W", True, False, True),  # W open, S wall, N open
    ],
)
def test_clear_predicates_by_direction(d, front, left, right):
    w = world(WALLS_AROUND)
    w.place_agent(2, 2, d)
    assert KarelWorld.frontIsClear(w) is front
    assert KarelWorld.leftIsClear(w) is left
    assert KarelWorld.rightIsClear(w) is right
    bits = w.abstract_state()
    assert bits == (front * 1) | (left * 2) | (right * 4)


def test_abstract_state_matches_the_generic_abstraction():
    from pbrlang.domains.base import make

    dom = make("karel-maze")
    generic = super(type(dom), dom).abstraction()  # Domain.abstraction over ground predicates
    fast = dom.abstraction()
    rng = random.Random(1)
    w = dom.reset(3)
    for _ in range(300):
        assert fast(w) == generic(w)
        w.step(rng.randrange(5))
        if w.done:
            w = dom.reset(rng.randrange(100))


# -------------------------------------------------------------- copy & compare
def test_copy_is_independent_and_equal():
    w = world()
    KarelWorld.put(w, "marker")
    c = w.copy()
    assert c == w and c.snapshot() == w.snapshot()
    assert hash(c.snapshot()) == hash(w.snapshot())
    KarelWorld.move(c)
    KarelWorld.put(c, "marker")
    assert c != w
    assert w.agent == (2, 2, "E") and w.total == 1
    assert c.total == 2


def test_snapshot_sees_every_part_of_the_state():
    base = world()
    variants = []
    for edit in (
        lambda w: KarelWorld.turnLeft(w),
        lambda w: KarelWorld.move(w),
        lambda w: KarelWorld.put(w),
        lambda w: setattr(w, "done", True),
    ):
        v = base.copy()
        edit(v)
        variants.append(v.snapshot())
    assert len({base.snapshot(), *variants}) == 5


def test_world_is_unhashable_but_snapshot_is_hashable():
    w = world()
    with pytest.raises(TypeError):
        hash(w)
    assert isinstance(hash(w.snapshot()), int)


# ------------------------------------------------------------------ observation
def test_observation_channels():
    w = load((DATA / "small.map").read_text())
    obs = w.observation()
    assert obs.shape == (5, 7, 16) and obs.dtype == bool
    assert obs[:, :, 5:].sum(axis=2).tolist() == np.ones((5, 7), int).tolist()  # one count each
    assert obs[:, :, :4].sum() == 1 and obs[1, 2, 1]  # agent at (1, 2) facing E
    assert obs[:, :, 4].sum() == sum(w.walls) and obs[0, :, 4].all() and obs[2, 2, 4]
    assert obs[1, 5, 5 + 3] and obs[3, 1, 5 + 10] and obs[3, 4, 6] and obs[1, 1, 5]
    assert obs[0, 0, 5]  # walls hold 0 markers, as in LEAPS
    u8 = w.observation(np.uint8)
    assert u8.dtype == np.uint8 and (u8 == obs).all()


# --------------------------------------------------------------------- text maps
def test_map_files_round_trip():
    for name in ("small.map", "agent_on_markers.map"):
        text = (DATA / name).read_text()
        w = load(text)
        assert dump(w) == text
        assert load(dump(w)) == w


def test_agent_on_markers_uses_header():
    w = load((DATA / "agent_on_markers.map").read_text())
    assert w.agent == (2, 3, "W") and w.markers_at(2, 3) == 4 and w.markers_at(3, 1) == 9
    assert KarelWorld.present(w)
    KarelWorld.turnLeft(w)
    KarelWorld.move(w)
    assert not dump(w).startswith("agent:")  # arrow inline again
    assert load(dump(w)) == w


def test_dump_header_choices():
    w = world()
    assert dump(w, header=True).splitlines()[0] == "agent: 2 2 E"
    assert load(dump(w, header=True)) == w
    assert "agent" not in dump(w, header=False)


def test_random_worlds_round_trip():
    rng = random.Random(7)
    for _ in range(30):
        h, wd = rng.randint(3, 9), rng.randint(3, 9)
        w = KarelWorld(h, wd, agent=(1, 1))
        for p in range(h * wd):
            r, c = divmod(p, wd)
            if 0 < r < h - 1 and 0 < c < wd - 1 and (r, c) != (1, 1):
                w.walls[p] = rng.random() < 0.2
                if not w.walls[p]:
                    w.markers[p] = rng.choice([0, 0, 1, 2, 10])
        w.markers[w.pos] = rng.choice([0, 3])
        w.dir = rng.randrange(4)
        w.total = sum(w.markers)
        assert load(dump(w)) == w


def test_map_indentation_and_blank_lines_are_ignored():
    assert world(ROOM) == world("\n\n" + ROOM.replace("    ", "") + "\n\n")


@pytest.mark.parametrize(
    "text, line, col, fragment",
    [
        ("#####\n#.>.#\n#.?.#\n#####\n", 3, 3, "unknown character '?'"),
        ("#####\n#.>.#\n#...\n#####\n", 3, 5, "row has 4 cells"),
        ("#####\n#.>..\n#...#\n#####\n", 2, 5, "border cell (1, 4)"),
        ("#####\n#...#\n#...#\n#####\n", 0, 0, "no agent"),
        ("#####\n#.>.#\n#.<.#\n#####\n", 3, 3, "second agent"),
        ("agent: 1 1 E\n#####\n#.>.#\n#####\n", 3, 3, "second agent"),
        ("agent: 0 0 E\n#####\n#...#\n#####\n", 1, 1, "on a wall"),
        ("agent: 1 1 Q\n#####\n#...#\n#####\n", 1, 1, "direction"),
        ("agent: 1\n#####\n#...#\n#####\n", 1, 1, "agent: ROW COL DIR"),
        ("size: 5\n#####\n#.>.#\n#####\n", 1, 1, "unknown header"),
        ("#####\n#.>.#\n#####\n\n#####\n", 5, 1, "after the end"),
        ("###\n#>#\n", 1, 1, "at least 3x3"),
    ],
)
def test_bad_maps_give_positioned_errors(text, line, col, fragment):
    with pytest.raises(MapError) as info:
        parse(text)
    err = info.value
    assert isinstance(err, ValueError)
    assert fragment in str(err)
    assert (err.line, err.col) == (line, col)
    if line and col:
        assert str(err).startswith(f"line {line}, col {col}: ")


def test_bad_map_file():
    with pytest.raises(MapError, match=r"^line 3, col 3: unknown character"):
        load((DATA / "bad_char.map").read_text())


# ---------------------------------------------------------------------- pictures
def test_render_text_is_the_map():
    w = load((DATA / "small.map").read_text())
    assert render_text(w) == (DATA / "small.map").read_text()


@pytest.mark.parametrize("cell", [1, 8, 16, 24])
def test_render_rgb(cell):
    w = load((DATA / "small.map").read_text())
    img = render_rgb(w, cell=cell)
    assert img.shape == (5 * cell, 7 * cell, 3) and img.dtype == np.uint8
    assert tuple(img[0, 0]) == WALL
    r, c = 1, 2
    tile = img[r * cell : (r + 1) * cell, c * cell : (c + 1) * cell].reshape(-1, 3)
    assert (tile == AGENT).all(axis=1).any()  # the agent is drawn on its cell
    other = img[3 * cell : 4 * cell, 4 * cell : 5 * cell].reshape(-1, 3)
    assert not (other == AGENT).all(axis=1).any()
    # a marker cell differs from an empty one
    empty = img[2 * cell : 3 * cell, 1 * cell : 2 * cell]
    marked = img[3 * cell : 4 * cell, 4 * cell : 5 * cell]
    assert cell == 1 or not np.array_equal(empty, marked)


def test_render_rgb_tracks_the_agent_direction():
    w = world()
    a = render_rgb(w)
    KarelWorld.turnLeft(w)
    assert not np.array_equal(a, render_rgb(w))
