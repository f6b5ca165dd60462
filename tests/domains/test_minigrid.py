"""MiniGrid domains: predicates and skills on the real minigrid state, rewards, determinism."""

import pytest

from pbrlang.domains.base import BadEnvArg, make, registered
from pbrlang.domains.minigrid.dsl import MINIGRID_SIGNATURE
from pbrlang.domains.minigrid.handwritten import Opens, _hallway
from pbrlang.runtime.outcome import Budget
from pbrlang.synth.program import Act, Program, While
from pbrlang.synth.rules import run_plain
from tests.cli.test_cli import assert_clean_error, pbr

IDS = [s.id for s in registered() if s.entry_point.startswith("pbrlang.domains.minigrid.")]
"""Every registered MiniGrid domain."""


def place(world, pos, direction):
    world.env.agent_pos, world.env.agent_dir = pos, direction


def find(world, kind):
    env = world.env
    return next((x, y) for x in range(env.width) for y in range(env.height)
                if (o := env.grid.get(x, y)) is not None and o.type == kind)


def test_registered_with_one_signature():
    assert len(IDS) >= 28 and "minigrid-lockedroom" in IDS
    for i in IDS:
        d = make(i)
        assert d.signature == MINIGRID_SIGNATURE and d.horizon > 0
        assert d.reset(0) is not d.reset(0)


def test_predicates_read_the_cells_around_the_agent():
    d = make("minigrid-findobject", size=5)
    w = d.reset(0)
    env = w.env
    gx, gy = find(w, "goal")
    env.grid.set(gx, gy, None)
    from minigrid.core.world_object import Goal
    env.grid.set(2, 1, Goal())
    place(w, (1, 1), 0)  # facing east, the goal ahead, the north wall on the left
    p = {name: d.predicate(name) for name in ("present", "leftIs", "rightIs", "frontIsClear", "leftIsClear", "rightIsClear")}
    assert p["present"](w, "goal") and p["frontIsClear"](w)  # the goal can be entered
    assert p["leftIs"](w, "wall") and not p["leftIsClear"](w)
    assert p["rightIsClear"](w) and not p["rightIs"](w, "goal")
    r = d.skill("move")(w)
    assert r == 1.0 and w.done and w.success and 0 < w.raw_reward < 1  # MiniGrid's discounted reward


def test_lava_is_never_clear_and_ends_the_episode():
    d = make("minigrid-lavacrossing")
    w = d.reset(1)
    env = w.env
    steps = ((1, 0), (0, 1), (-1, 0), (0, -1))  # MiniGrid's directions 0..3
    x, y, k = next((x, y, k) for x in range(1, env.width - 1) for y in range(1, env.height - 1) for k in range(4)
                   if (o := env.grid.get(x, y)) is not None and o.type == "lava"
                   and env.grid.get(x - steps[k][0], y - steps[k][1]) is None)
    place(w, (x - steps[k][0], y - steps[k][1]), k)  # lava ahead
    assert d.predicate("present")(w, "lava") and not d.predicate("frontIsClear")(w)
    assert d.skill("move")(w) == 0.0 and w.done and not w.success


def test_doors_keys_and_toggle():
    d = make("minigrid-doorkey", size=6)
    w = d.reset(2)
    kx, ky = find(w, "key")
    dx, dy = find(w, "door")
    present = d.predicate("present")
    env = w.env
    # the key: pickUp(box) does nothing, pickUp(key) takes it
    for direction, (ax, ay) in enumerate([(kx - 1, ky), (kx, ky - 1), (kx + 1, ky), (kx, ky + 1)]):
        if env.grid.get(ax, ay) is None and 0 < ax < env.width - 1 and 0 < ay < env.height - 1:
            place(w, (ax, ay), direction)
            break
    assert present(w, "key")
    d.skill("pickUp")(w, "box")
    assert env.carrying is None and present(w, "key")
    d.skill("pickUp")(w, "key")
    assert env.carrying is not None and env.carrying.type == "key"
    place(w, (dx - 1, dy), 0)  # the locked door is ahead
    assert present(w, "lockedDoor") and present(w, "door") and not present(w, "closedDoor")
    assert not d.predicate("frontIsClear")(w)
    d.skill("toggle")(w)
    assert present(w, "door") and not present(w, "lockedDoor") and d.predicate("frontIsClear")(w)


def test_same_seed_same_world_and_copies_are_independent():
    d = make("minigrid-multiroom")
    a, b = d.reset(7), d.reset(7)
    assert a.snapshot() == b.snapshot()
    c = a.copy()
    d.skill("turnLeft")(c)
    assert c.snapshot() != a.snapshot() and a.snapshot() == b.snapshot()


def _random_actions(rng, n: int = 300) -> list[int]:
    """Every action, forward (towards objects) more often than at random."""
    return [2 if rng.random() < 0.3 else rng.randrange(7) for _ in range(n)]


@pytest.mark.parametrize("task", IDS)
def test_a_copy_steps_exactly_like_minigrid_on_a_deep_copy_and_leaves_the_original_alone(task):
    """``MiniGridWorld.copy`` shares the grid until a grid action, and turns and moves
    replay MiniGrid's memoized effect: check both against MiniGrid's own ``step`` on a
    deep copy, on random action sequences (pick-ups, drops and toggles included), with
    the memo warmed by earlier runs from the same start."""
    import copy
    import random

    d = make(task)
    rng = random.Random(task)
    for seed in range(4):
        start = d.reset(seed)
        before = start.snapshot()
        for run in range(3):
            fast, slow = start.copy(), start.copy()
            slow.env, slow.moves = copy.deepcopy(start.env), None  # MiniGrid's step every time
            for i, action in enumerate(_random_actions(rng)):
                r_fast, r_slow = fast.step(action), slow.step(action)
                assert r_fast == r_slow and fast.snapshot() == slow.snapshot()
                assert fast.raw_reward == slow.raw_reward
                # the cells copied and keyed are exactly those holding a mutable object now
                assert fast.movable == tuple(i for i, o in enumerate(slow.env.grid.grid)
                                             if o is not None and o.type in ("door", "key", "ball", "box"))
                if i == 100:  # a copy in mid-episode acts on its own
                    mid = fast.snapshot()
                    other = fast.copy()
                    for a in _random_actions(rng, 50):
                        other.step(a)
                    assert fast.snapshot() == mid
                if fast.done:
                    break
        assert start.snapshot() == before


def test_left_and_right_see_along_the_row_until_sight_is_blocked():
    from minigrid.core.world_object import Door, Goal, Key, Wall

    d = make("minigrid-findobject", size=9)
    w = d.reset(0)
    env = w.env
    for x in range(1, 8):
        for y in range(1, 8):
            env.grid.set(x, y, None)
    place(w, (4, 4), 3)  # facing north: left is west, right is east
    left, right, present = (d.predicate(n) for n in ("leftIs", "rightIs", "present"))
    env.grid.set(1, 4, Goal())  # three cells west: within the view
    assert left(w, "goal") and not right(w, "goal") and not present(w, "goal")
    env.grid.set(2, 4, Wall())  # a wall in between blocks sight
    assert not left(w, "goal") and left(w, "wall")
    env.grid.set(7, 4, Key())  # three cells east, in sight
    assert right(w, "key")
    env.grid.set(6, 4, Door("red", is_open=True))  # an open door lets sight through
    assert right(w, "key") and right(w, "door")
    env.grid.set(6, 4, Door("red"))  # a closed one does not
    assert not right(w, "key") and right(w, "closedDoor")
    env.grid.set(2, 4, None)
    assert left(w, "goal")
    place(w, (5, 4), 3)  # the goal now four cells west: beyond the agent's view
    assert not left(w, "goal")


@pytest.mark.parametrize("task", IDS)
def test_the_one_look_abstraction_equals_the_predicates(task):
    import random

    from pbrlang.domains.base import Domain

    d = make(task)
    fast, slow = d.abstraction(), Domain.abstraction(d)
    rng = random.Random(task)
    for seed in range(3):
        for run in range(3):  # later runs from the seed's start meet alpha's memo of earlier ones
            w = d.reset(seed)
            for _ in range(200):
                assert fast(w) == slow(w)
                w.step(rng.choice((0, 1, 2, 2, 2, 3, 4, 5)))
                if w.done:
                    break


def test_cycle_skipping_is_exact_on_minigrid():
    d = make("minigrid-crossing")
    spin = Program((While((3, True), (Act("turnLeft"),)),), 0)  # while (frontIsClear()) turnLeft
    mask = (1 << len(d.signature.ground_predicates())) - 1
    b = Budget().resolve(d.horizon)
    for seed in range(5):
        fast = run_plain(spin, d.reset(seed), {"turnLeft": d.skill("turnLeft")}, d.abstraction(), mask,
                         b.horizon, b.fuel, cycles=d.cycle_keys())
        slow = run_plain(spin, d.reset(seed), {"turnLeft": d.skill("turnLeft")}, d.abstraction(), mask,
                         b.horizon, b.fuel)
        assert (fast.status, fast.steps, fast.reward) == (slow.status, slow.steps, slow.reward)


def test_bad_env_args():
    with pytest.raises(BadEnvArg):
        make("minigrid-doorkey", color=3)
    with pytest.raises(BadEnvArg):
        make("minigrid-doorkey", size=0)
    assert_clean_error(pbr("envs", "--show", "minigrid-doorkey", "--env-arg", "color=3"), "unknown env arg 'color'")


def test_grid_sizes_are_bounded_with_the_allowed_range_named(tmp_path):
    """A huge size used to end in a MemoryError (MiniGrid allocates the grid), a small
    or even one in an AssertionError or a hang deep in MiniGrid's layout code."""
    for task, args, fragment in (("minigrid-findobject", {"size": 100000}, "size = 4..64"),
                                 ("minigrid-findobject", {"size": 3}, "size = 4..64"),
                                 ("minigrid-crossing", {"size": 8}, "size = 5, 7, ..., 63 (MiniGrid's crossings need an odd size)"),
                                 ("minigrid-doorkey-key", {"size": 4}, "size = 5..64"),
                                 ("minigrid-unlockpickup-enter", {"room_size": 3}, "room_size = 4..32"),
                                 ("minigrid-multiroom", {"num_rooms": 50}, "num_rooms = 1..6"),
                                 ("minigrid-multiroom-open", {"max_room_size": 25}, "max_room_size = 4..10")):
        with pytest.raises(BadEnvArg, match="out of range") as e:
            make(task, **args)
        assert fragment in str(e.value)
    prog = tmp_path / "p.pbr"
    prog.write_text("move();\n")
    assert_clean_error(pbr("run", prog, "--env", "minigrid-findobject", "--env-arg", "size=100000"),
                       "size=100000 is out of range", "4..64")


@pytest.mark.parametrize("task", IDS)
def test_every_task_lays_out_at_the_ends_of_its_ranges(task):
    """The bounds are MiniGrid's: each task builds its worlds with every bounded env arg
    at its least value, and at its greatest."""
    d = make(task)
    bounded = {k: v.range for k, v in type(d).ARGS.items() if len(v.range) < 1000}
    for end in (0, -1):
        d = make(task, **{k: r[end] for k, r in bounded.items()})
        for seed in range(3):
            assert d.reset(seed).env.grid.width >= 4


def test_lockedroom_sizes_off_its_layout_are_refused_and_the_others_keep_walls_round():
    """MiniGrid's LockedRoom puts rooms over the outer wall unless size = 6k + 1: a key
    there is off the map (an assertion deep in MiniGrid), so such sizes are a bad env arg."""
    for size in (21, 22, 7):
        with pytest.raises(BadEnvArg, match="6k \\+ 1"):
            make("minigrid-lockedroom", size=size)
    with pytest.raises(BadEnvArg):
        make("minigrid-lockedroom-key", size=20)  # the curriculum steps share the check
    for size in (13, 25):
        d = make("minigrid-lockedroom", size=size)
        for seed in range(20):
            g = d.reset(seed).env.grid
            edge = [(x, y) for x in range(g.width) for y in range(g.height)
                    if x in (0, g.width - 1) or y in (0, g.height - 1)]
            assert all(g.get(x, y) is not None and g.get(x, y).type == "wall" for x, y in edge)


def test_run_a_program_on_minigrid(tmp_path):
    prog = tmp_path / "p.pbr"
    prog.write_text("while (not present(goal)) {\n    if (not frontIsClear()) {\n        turnRight();\n    }\n    move();\n}\nmove();\n")
    r = pbr("run", prog, "--env", "minigrid-findobject", "--seeds", "20", "--json")
    assert r.returncode == 0, r.stderr
    import json
    rec = json.loads(r.stdout)
    assert 0 < rec["success_rate"] < 1 and rec["per_episode"][0]["seed"] == 0
    # MiniGrid's own discounted reward, per episode and on average: below the success count
    assert 0 < rec["mean_raw_reward"] < rec["success_rate"]
    assert all((e["raw_reward"] > 0) == e["success"] for e in rec["per_episode"])


def test_unlockpickup_is_minigrids_own_and_takes_a_room_size():
    import gymnasium as gym
    import minigrid  # noqa: F401  (registers MiniGrid's ids)

    d = make("minigrid-unlockpickup")
    ref = gym.make("MiniGrid-UnlockPickup-v0").unwrapped
    for seed in range(3):
        ref.reset(seed=seed)
        w = d.reset(seed)
        assert (w.env.grid.encode() == ref.grid.encode()).all() and tuple(w.env.agent_pos) == tuple(ref.agent_pos)
        assert d.horizon == ref.max_steps
    big = make("minigrid-unlockpickup", room_size=8)
    assert big.reset(0).env.width == 15 and big.horizon == 8 * 8**2


def test_subgoal_tasks_end_on_picking_up_the_key_or_opening_the_locked_door():
    key_task, unlock_task = make("minigrid-doorkey-key"), make("minigrid-doorkey-unlock")
    w = key_task.reset(2)
    assert w.snapshot() == make("minigrid-doorkey").reset(2).snapshot()  # the same worlds as DoorKey
    kx, ky = find(w, "key")
    dx, dy = find(w, "door")

    def face_key(world):
        env = world.env
        for direction, (ax, ay) in enumerate([(kx - 1, ky), (kx, ky - 1), (kx + 1, ky), (kx, ky + 1)]):
            if env.grid.get(ax, ay) is None and 0 < ax < env.width - 1 and 0 < ay < env.height - 1:
                place(world, (ax, ay), direction)
                return

    face_key(w)
    assert key_task.skill("turnLeft")(w) == 0.0 and not w.done
    key_task.skill("turnRight")(w)
    # rewarded like a goal, but the episode goes on: the program has to end by itself
    assert key_task.skill("pickUp")(w, "key") == 1.0 and w.success and not w.done and 0 < w.raw_reward < 1
    raw = w.raw_reward
    assert key_task.skill("put")(w, "key") == 0.0 and key_task.skill("pickUp")(w, "key") == 0.0
    assert w.raw_reward == raw  # the event counts once
    w = unlock_task.reset(2)
    face_key(w)
    assert unlock_task.skill("pickUp")(w, "key") == 0.0 and not w.done  # the key alone is not the subgoal
    place(w, (dx - 1, dy), 0)
    assert unlock_task.skill("toggle")(w) == 1.0 and w.success and not w.done
    assert w.copy().subgoal == Opens("lockedDoor")
    door_task = make("minigrid-doorkey-door")
    w = door_task.reset(2)
    assert w.env.carrying.type == "key" and not any(o is not None and o.type == "key" for o in w.env.grid.grid)
    place(w, (dx - 1, dy), 1)  # beside the door, facing south
    assert door_task.skill("turnRight")(w) == 0.0 and not w.success  # facing west
    place(w, (dx - 1, dy), 1)
    assert door_task.skill("turnLeft")(w) == 1.0 and w.success and not w.done  # facing it (east)


def test_the_unlockpickup_key_and_door_worlds_are_doorkeys_steps_in_its_layout():
    """The validation worlds of DoorKey's key and door steps (``validation_envs``)."""
    key_task, door_task = make("minigrid-unlockpickup-key"), make("minigrid-unlockpickup-door")
    w = key_task.reset(3)
    assert w.snapshot() == make("minigrid-unlockpickup").reset(3).snapshot()  # UnlockPickup's own worlds
    kx, ky = find(w, "key")
    place(w, (kx - 1, ky), 0) if w.env.grid.get(kx - 1, ky) is None else place(w, (kx + 1, ky), 2)
    assert key_task.skill("pickUp")(w, "key") == 1.0 and w.success and not w.done  # the box is not the subgoal
    w = door_task.reset(3)
    assert w.env.carrying.type == "key" and not any(o is not None and o.type == "key" for o in w.env.grid.grid)
    dx, dy = find(w, "door")
    place(w, (dx - 1, dy), 1)  # before the door, facing south
    assert door_task.skill("turnLeft")(w) == 1.0 and w.success and not w.done  # facing it (east)
    assert door_task.signature == make("minigrid-doorkey-door").signature


def _act(task, world, names):
    return [task.skill(n)(world, "key") if n == "put" else task.skill(n)(world) for n in names]


def test_the_unlockpickup_steps_start_at_the_unlocked_door_and_end_with_free_hands():
    drop = make("minigrid-unlockpickup-drop")
    w = drop.reset(0)
    assert w.env.carrying.type == "key" and not any(o is not None and o.type == "key" for o in w.env.grid.grid)
    assert drop.predicate("present")(w, "door") and drop.predicate("frontIsClear")(w)  # open, not locked
    assert _act(drop, w, ["turnLeft", "turnLeft", "put", "turnLeft"]) == [0.0] * 4  # hands free, facing away
    assert _act(drop, w, ["turnLeft"]) == [1.0] and w.success and not w.done
    enter = make("minigrid-unlockpickup-enter")
    seed = next(s for s in range(50) if find(enter.reset(s), "box")[0] > enter.reset(s).env.door_pos[0] + 2)
    w = enter.reset(seed)
    walk = ["turnLeft", "turnLeft", "put", "turnLeft", "turnLeft", "move", "move", "turnLeft", "turnLeft"]
    assert _act(enter, w, walk) == [0.0] * 9
    shut = w.copy()
    assert _act(enter, shut, ["toggle"]) == [1.0] and not shut.done  # past the door, shut, hands free
    held = enter.reset(seed)
    assert _act(enter, held, walk[5:] + ["toggle"]) == [0.0] * 5  # shut in, but the key still in hand
    boxed = next(s for s in range(200) if find(enter.reset(s), "box") == (enter.reset(s).env.door_pos[0] + 1,
                                                                          enter.reset(s).env.door_pos[1]))
    w = enter.reset(boxed)  # the box right behind the door: picking it up ends UnlockPickup, and counts
    assert _act(enter, w, walk[:6]) == [0.0] * 6 and enter.skill("pickUp")(w, "box") == 1.0 and w.done
    w = enter.reset(boxed)
    assert _act(enter, w, walk[:6] + ["toggle", "move", "turnLeft", "turnLeft"]) == [0.0] * 10
    assert w.env.grid.get(*w.env.door_pos).is_open and w.env.agent_pos[0] == w.env.door_pos[0] + 1
    assert enter.skill("toggle")(w) == 0.0  # shut in with free hands, but the box was toggled away


def test_the_open_subgoal_ends_on_opening_a_closed_door():
    d = make("minigrid-multiroom-door")
    w = d.reset(0)
    x, y = find(w, "door")
    env = w.env
    for direction, (ax, ay) in enumerate([(x - 1, y), (x, y - 1), (x + 1, y), (x, y + 1)]):
        if env.grid.get(ax, ay) is None and make("minigrid-multiroom").reset(0).env.grid.get(ax, ay) is None:
            place(w, (ax, ay), direction)
            if d.predicate("present")(w, "closedDoor"):
                break
    assert d.predicate("present")(w, "closedDoor")
    assert d.skill("toggle")(w) == 1.0 and w.success


def test_the_multiroom_programs_in_the_docs_still_solve_it():
    """results/README.md lists them: hand-written ones, and the synthesized ones
    with 15 training seeds (each directory is its own library)."""
    import json
    from pathlib import Path

    docs = Path(__file__).parents[2] / "results"
    for prog, env in (("minigrid-hand/multiroom_door.pbr", "minigrid-multiroom-door"),
                      ("minigrid-hand/multiroom.pbr", "minigrid-multiroom"),
                      ("minigrid-seeds15/multiroom.pbr", "minigrid-multiroom"),
                      ("minigrid-hand/lockedroom_key.pbr", "minigrid-lockedroom-key"),
                      ("minigrid-hand/lockedroom.pbr", "minigrid-lockedroom")):
        r = pbr("run", docs / prog, "--env", env, "--seeds", "100", "--json", "--no-episodes")
        assert r.returncode == 0, r.stderr
        assert json.loads(r.stdout)["mean_reward"] == 1.0
    trial = docs / "minigrid" / "minigrid" / "trial0"  # the bench's LockedRoom, on its library
    r = pbr("run", trial / "lockedroom.pbr", "--env", "minigrid-lockedroom", "--lib", trial / "lib",
            "--seeds", "100", "--json", "--no-episodes")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["mean_reward"] == 1.0


LOOK = """while (frontIsClear()) { if (leftIs(key)) { turnLeft(); } if (rightIs(key)) { turnRight(); } move(); }
if (rightIs(key)) { turnRight(); }
if (leftIs(key)) { turnLeft(); move(); }
if (frontIsClear()) { move(); }
pickUp(key);
"""


def _mean(tmp_path, source, env, seeds=200):
    import json
    prog = tmp_path / "p.pbr"
    prog.write_text(source)
    r = pbr("run", prog, "--env", env, "--seeds", str(seeds), "--json", "--no-episodes")
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)["mean_reward"]


def test_the_lockedroom_look_starts_at_an_open_door_and_ends_with_the_key_or_at_the_far_wall(tmp_path):
    d = make("minigrid-lockedroom-look")
    worlds = [d.reset(s) for s in range(40)]
    for w in worlds:
        assert d.predicate("present")(w, "door") and d.predicate("frontIsClear")(w)  # open, in front
    assert 8 < sum(w.env.key_behind for w in worlds) < 32
    assert _mean(tmp_path, LOOK, "minigrid-lockedroom-look") == 1.0
    assert _mean(tmp_path, "while (frontIsClear()) { move(); }\n", "minigrid-lockedroom-look") < 0.7  # keys missed
    # the key counts while the agent faces the cell it lay in: walking on gives it back
    import json
    seed = next(s for s in range(40) if worlds[s].env.key_behind)
    walk_on = LOOK + "turnLeft();\nwhile (frontIsClear()) { move(); }\n"
    prog = tmp_path / "w.pbr"
    prog.write_text(walk_on)
    r = pbr("run", prog, "--env", "minigrid-lockedroom-look", "--seed", str(seed), "--json", "--no-episodes")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["mean_reward"] == 0.0


def test_a_lockedroom_visit_counts_only_after_the_room_was_looked_through_and_where_the_run_ends(tmp_path):
    d = make("minigrid-lockedroom-visit")
    assert 4 < sum(d.reset(s).env.key_behind for s in range(60)) < 20  # the faced room: any of the six
    seed = next(s for s in range(50) if not d.reset(s).env.key_behind and not d.predicate("present")(d.reset(s), "lockedDoor"))
    w = d.reset(seed)
    assert d.predicate("present")(w, "closedDoor")
    # straight to the opposite door without looking: nothing
    assert _act(d, w, ["turnLeft", "turnLeft", "move", "move"]) == [0.0] * 4
    back = ("if (not frontIsClear()) {\n    if (present(lockedDoor)) { turnLeft(); turnLeft(); move(); move(); }\n"
            "    else { turnLeft(); turnLeft(); while (leftIsClear()) { move(); } move(); move(); move(); }\n}\n")
    assert _mean(tmp_path, "toggle();\n" + LOOK + back, "minigrid-lockedroom-visit") == 1.0
    # the reward is where the run ends: stepping off the target gives it back
    w = d.reset(seed)
    far = [d.skill("toggle")(w)] + _act(d, w, ["move"] * 8) + _act(d, w, ["turnLeft", "turnLeft"] + ["move"] * 9)
    assert sum(far) == 1.0 and w.success
    assert _act(d, w, ["turnLeft"]) == [-1.0] and not w.success


def test_the_lockedroom_sweep_steps_have_their_hand_written_solutions(tmp_path):
    corner = "while (frontIsClear()) { move(); }\nturnLeft();\nwhile (frontIsClear()) { move(); }\n"
    assert _mean(tmp_path, corner, "minigrid-lockedroom-corner") == 1.0
    start = corner + "while (not rightIs(door)) { if (frontIsClear()) { move(); } else { turnLeft(); } }\nturnRight();\n"
    assert _mean(tmp_path, start, "minigrid-lockedroom-start") == 1.0
    assert _mean(tmp_path, corner, "minigrid-lockedroom-start") == 0.0
    nxt = "while (not rightIs(door)) { if (present(door)) { turnLeft(); } move(); }\nturnRight();\n"
    assert _mean(tmp_path, nxt, "minigrid-lockedroom-next") == 1.0
    back = ("if (present(lockedDoor)) { turnLeft(); turnLeft(); move(); move(); return; }\n"
            "turnLeft(); turnLeft();\nwhile (leftIsClear()) { move(); }\nmove(); move(); move();\n")
    assert _mean(tmp_path, back, "minigrid-lockedroom-back") == 1.0
    leave = ("while (not present(door)) { if (frontIsClear()) { move(); } else { turnLeft(); }\n"
             "    if (rightIs(door)) { turnRight(); } }\n")
    assert _mean(tmp_path, leave, "minigrid-lockedroom-leave") == 1.0
    out = "move(); move(); move(); turnRight();\n"
    assert _mean(tmp_path, out, "minigrid-lockedroom-out") == 1.0
    assert _mean(tmp_path, "move(); move(); turnRight();\n", "minigrid-lockedroom-out") == 0.0  # not the middle column
    assert _mean(tmp_path, "move(); move(); move(); turnLeft();\n", "minigrid-lockedroom-out") == 0.0  # the other way
    find = ("while (not leftIs(lockedDoor)) { if (rightIs(lockedDoor)) { turnLeft(); turnLeft(); }\n"
            "    else if (frontIsClear()) { move(); } else { turnLeft(); turnLeft(); } }\nturnLeft(); move();\n")
    assert _mean(tmp_path, find, "minigrid-lockedroom-find") == 1.0
    assert _mean(tmp_path, leave + out + find, "minigrid-lockedroom-door") == 1.0
    goal = ("move();\nwhile (not present(goal)) { if (leftIs(goal)) { turnLeft(); }\n"
            "    if (rightIs(goal)) { turnRight(); } move(); }\nmove();\n")
    assert _mean(tmp_path, goal, "minigrid-lockedroom-goal") == 1.0
    assert _mean(tmp_path, leave + find, "minigrid-lockedroom-door") < 0.6  # searched from the room's door
    d = make("minigrid-lockedroom-leave")
    for w in (d.reset(s) for s in range(20)):  # facing the key's empty cell, never the hallway
        assert w.env.carrying.type == "key" and d.predicate("frontIsClear")(w)
        assert w.env.agent_dir != (0 if w.env.agent_pos[0] < _hallway(w.env)[0] else 2)
    d = make("minigrid-lockedroom-door")
    w = d.reset(3)
    assert w.env.carrying.type == "key" and len(w.env.targets) == 1
    (pos, direction), = w.env.targets
    place(w, pos, (direction + 1) % 4)  # beside the target's direction: a left turn faces the locked door
    assert d.skill("turnLeft")(w) == 1.0 and d.predicate("present")(w, "lockedDoor")


UNLOCKPICKUP_DROP = """turnLeft();
if (not frontIsClear()) {
    turnLeft();
    put(key);
    turnRight();
} else {
    put(key);
}
turnRight();
"""


@pytest.mark.parametrize("task, candidates, program", [
    ("lockedroom-out", 58, "move();\nmove();\nmove();\nturnRight();\n"),  # a held subgoal, a prepared start
    ("unlockpickup-drop", 879, UNLOCKPICKUP_DROP),  # an event subgoal, a put
])
def test_small_minigrid_searches_give_their_recorded_program_and_candidates(tmp_path, task, candidates, program):
    """Refactoring the domain must not change a search: these are run seed 0's, as
    recorded in results/minigrid-split/ (benchmarks/minigrid_same_search.py checks them all)."""
    import json
    from pathlib import Path

    tasks = Path(__file__).parents[2] / "tasks" / "minigrid"
    r = pbr("synth", tasks / f"{task}.toml", "--seed", "0", "--workers", "1", "--json", "--eval-seeds", "20",
            "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout)
    assert (rec["status"], rec["candidates"], rec["program"]) == ("solved", candidates, program)


def test_every_minigrid_id_is_documented():
    from pathlib import Path

    page = (Path(__file__).parents[2] / "docs" / "domains" / "minigrid.md").read_text()
    assert [i for i in IDS if f"`{i}`" not in page] == []
