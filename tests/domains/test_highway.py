"""The highway domain: predicates on hand-placed traffic, skills, copies, Theorem 4.1,
a hand-written program's rewards, env args, and the message when highway-env is missing.

Light traffic (few vehicles) keeps it fast: highway-env simulates in pure Python.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("highway_env")

from pbrlang.cli import main  # noqa: E402
from pbrlang.domains.base import make  # noqa: E402
from pbrlang.domains.highway import dsl  # noqa: E402
from pbrlang.lang.parser import parse  # noqa: E402

HAND = Path(__file__).parents[2] / "benchmarks" / "highway_hand" / "pass-left.pbr"


def empty_road(lane: int, lanes: int = 3, speed: float = 25.0, **env_args):
    """A world with no other traffic, the ego car alone in ``lane`` at ``speed``."""
    d = make("highway-fast", vehicles=0, lanes=lanes, **env_args)
    w = d.reset(0)
    ego = w.env.vehicle
    road = w.env.road
    index = ("0", "1", lane)
    ego.position = road.network.get_lane(index).position(100.0, 0.0)
    ego.heading, ego.speed = 0.0, speed
    ego.lane_index = ego.target_lane_index = index
    ego.lane = road.network.get_lane(index)
    return d, w


def place(w, lane: int, ahead: float, speed: float):
    """Put a car ``ahead`` metres (centre to centre) in front of the ego car in ``lane``."""
    from highway_env.vehicle.kinematics import Vehicle

    road = w.env.road
    x = w.env.vehicle.position[0] + ahead
    v = Vehicle(road, road.network.get_lane(("0", "1", lane)).position(x, 0.0), 0.0, speed)
    road.vehicles.append(v)
    return v


def truth(w) -> dict[str, bool]:
    return {name: f(w) for name, f in dsl.PREDICATES.items()}


def test_front_is_clear_is_time_to_collision_against_the_threshold():
    # closing at 5 m/s; 5 m of car lengths, margin 0: a 10 m gap is 2 s, a 20 m gap 4 s
    _, w = empty_road(1, margin=0.0)
    car = place(w, 1, 15.0, 20.0)
    assert dsl.ttc(w.env.road.network.get_lane(("0", "1", 1)), w.env.vehicle, car) == pytest.approx(2.0)
    assert not truth(w)["frontIsClear"]
    car.position[0] += 10.0  # 4 s
    assert truth(w)["frontIsClear"]
    car.speed = 26.0  # pulling away: never
    car.position[0] -= 17.0
    assert truth(w)["frontIsClear"]
    # the default margin counts 5 m more as touching: 4 s becomes 3 s, still clear; 3.5 s is not
    _, w = empty_road(1)
    place(w, 1, 5.0 + 5.0 + 20.0, 20.0)
    assert truth(w)["frontIsClear"]
    _, w = empty_road(1)
    place(w, 1, 5.0 + 5.0 + 14.0, 20.0)
    assert not truth(w)["frontIsClear"]


def test_a_side_lane_is_clear_only_if_it_exists_and_nothing_closes_in_ahead_or_behind():
    _, w = empty_road(0)
    t = truth(w)
    assert not t["leftIsClear"] and t["rightIsClear"] and t["frontIsClear"] and not t["onRightmostLane"]
    _, w = empty_road(2)
    t = truth(w)
    assert t["leftIsClear"] and not t["rightIsClear"] and t["onRightmostLane"]
    _, w = empty_road(0, lanes=1)
    t = truth(w)
    assert not t["leftIsClear"] and not t["rightIsClear"] and t["onRightmostLane"]
    _, w = empty_road(1, margin=0.0)
    place(w, 0, -15.0, 30.0)  # a faster car 2 s behind in the left lane
    place(w, 2, 25.0, 25.0)  # a car ahead at the same speed in the right lane
    t = truth(w)
    assert not t["leftIsClear"] and t["rightIsClear"] and t["frontIsClear"]
    _, w = empty_road(1)
    place(w, 2, 2.0, 25.0)  # alongside: touching
    assert not truth(w)["rightIsClear"]


def test_skills_are_highway_envs_meta_actions():
    d, w = empty_road(0)
    ego = w.env.vehicle
    assert not truth(w)["atTopSpeed"]
    assert d.skill("faster")(w) == 0.0  # top speed, but not in the right-most lane
    assert ego.target_speed == 30.0 and truth(w)["atTopSpeed"]
    d.skill("laneLeft")(w)  # at the road's edge: nothing changes
    assert ego.target_lane_index[2] == 0
    d.skill("laneRight")(w)
    assert ego.target_lane_index[2] == 1
    assert d.skill("laneRight")(w) == 1.0  # right-most lane at top speed: rewarded
    assert w.env.vehicle.lane_index[2] == 2 or w.env.vehicle.target_lane_index[2] == 2
    d.skill("slower")(w)
    assert ego.target_speed == 25.0 and not truth(w)["atTopSpeed"]
    assert d.skill("idle")(w) == 0.0
    assert w.sim_steps == 6 * 5 and w.policy_steps == 6  # highway-fast: 5 frames a policy step


def test_copies_replay_exactly_and_reset_is_deterministic():
    d = make("highway-fast", vehicles=8)
    w = d.reset(3)
    for a in ("faster", "laneRight", "idle"):
        d.skill(a)(w)
    c = w.copy()
    plan = ("faster", "laneLeft", "slower", "idle", "laneRight", "faster")
    for a in plan:
        if not c.done:
            d.skill(a)(c)
    again = w.copy()
    for a in plan:
        if not again.done:
            d.skill(a)(again)
    assert c.snapshot() == again.snapshot() and c.snapshot() != w.snapshot()
    assert make("highway-fast", vehicles=8).reset(3).snapshot() == d.reset(3).snapshot()


def test_theorem_4_1_reduce_equals_a_plain_run():
    """REDUCE's run of a program (resuming copies at holes) ends as a plain run does."""
    from pbrlang.synth import driver
    from pbrlang.synth.complete import PBRProg
    from pbrlang.synth.task import Task

    task = Task(env="highway-fast", env_args={"vehicles": 6, "step_reward": 0.02}, horizon=12, threshold=0.1,
                name="hw", sketch="while (not crashed()) { ??C }", train_seeds=2, max_candidates=25)
    domain = make(task.env, **task.env_args)
    s = PBRProg(domain, driver.sketch_program(task.sketch, domain), driver.configure(task, domain, 0))
    res = s.run(time_budget=20)
    assert res.program is not None
    checked = 0
    for k in range(2):
        red = s.reduce(res.program, k)
        if red.program is None or red.partial:
            continue
        plain = s.plain(red.program, k)
        assert (plain.reward, plain.status, plain.steps) == (red.reward, red.status, red.steps)
        assert red.steps > 0
        checked += 1
    assert checked


def test_a_hand_written_program_earns_its_pinned_rewards():
    from pbrlang.lang.loader import load
    from pbrlang.runtime.evaluate import SerialEvaluator

    d = make("highway-fast", vehicles=10)
    ev = SerialEvaluator().evaluate(load(str(HAND)).linked(), d, range(3))
    assert [e.reward for e in ev.episodes] == [15.0, 2.0, 11.0]
    assert [e.steps for e in ev.episodes] == [50, 19, 50]  # seed 1 ends in a crash
    assert [e.success for e in ev.episodes] == [True, False, True]
    assert [e.extras["rightmost_top_steps"] for e in ev.episodes] == [15.0, 2.0, 11.0]


def test_highway_envs_reward_scores_the_same_drive_with_its_own_terms():
    from pbrlang.lang.loader import load
    from pbrlang.runtime.evaluate import SerialEvaluator

    d = make("highway-fast", vehicles=10, reward="highway-env")
    ev = SerialEvaluator().evaluate(load(str(HAND)).linked(), d, range(3))
    assert [e.steps for e in ev.episodes] == [50, 19, 50]  # the same trajectories as above
    assert [e.extras["rightmost_top_steps"] for e in ev.episodes] == [15.0, 2.0, 11.0]
    crashed = ev.episodes[1]
    assert crashed.extras["crashed"] == 1.0 and crashed.reward < 19 * 0.5 - 1 + 1e-9  # -1 on the crash
    for e in (ev.episodes[0], ev.episodes[2]):  # 0.1 x lane share + 0.4 x speed share, a step
        assert 0.3 * e.extras["rightmost_top_steps"] < e.reward <= 0.5 * 50


def test_envs_show_prints_the_signature(capsys):
    assert main(["envs", "--show", "highway"]) == 0
    text = capsys.readouterr().out
    assert "predicate frontIsClear();" in text and "skill laneRight();" in text and "horizon 50" in text
    parse(text)


@pytest.mark.parametrize("arg, message", [
    ("lanes=-1", "lanes=-1 is out of range"),
    ("vehicles=2.5", "must be an integer"),
    ("speed=3", "unknown env arg 'speed'"),
    ("ttc=inf", "ttc=inf is out of range"),
    ("reward=speed", "must be one of: rightmost, highway-env"),
])
def test_bad_env_args_exit_2_with_one_clear_line(arg, message, capsys):
    assert main(["envs", "--show", "highway", "--env-arg", arg]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_listing_domains_and_fmt_import_no_highway_env(tmp_path):
    program = tmp_path / "p.pbr"
    program.write_text("while (not crashed()) {  faster(); }\n")
    code = textwrap.dedent(f"""
        import sys
        from pbrlang.cli import main
        assert main(["fmt", {str(program)!r}]) == 0
        assert main(["envs"]) == 0
        assert main(["check", {str(program)!r}]) == 0
        bad = [m for m in sys.modules if m.split(".")[0] == "highway_env" or m.startswith("pbrlang.domains.highway")]
        assert not bad, bad
        """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert program.read_text() == "while (not crashed()) {\n    faster();\n}\n"


def test_without_highway_env_the_domain_is_listed_with_what_to_install(tmp_path):
    program = tmp_path / "p.pbr"
    program.write_text("idle();\n")
    code = textwrap.dedent(f"""
        import sys
        sys.modules["highway_env"] = None  # as if it were not installed
        from pbrlang.cli import main
        assert main(["envs"]) == 0
        sys.exit(main(["run", {str(program)!r}, "--env", "highway"]))
        """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    listing = "".join(c for c in r.stdout if c.isascii() and not c.isspace())  # the table's cells, unwrapped
    assert "highway-fast" in listing and "notinstalled:pipinstall'highway-env>=1.12,<1.13'" in listing
    assert "pip install 'pbrlang[highway]'" in r.stderr and "Traceback" not in r.stderr


def test_the_shipped_program_checks_against_the_domain_and_is_formatted():
    from pbrlang.lang.check import check
    from pbrlang.lang.loader import load
    from pbrlang.lang.parser import read_source
    from pbrlang.lang.printer import print_program

    path = Path(__file__).parents[2] / "programs" / "highway" / "highway.pbr"
    loaded = load(str(path))
    check(loaded.program, make("highway-fast").signature, imported=loaded.imported, file=loaded.file,
          source=loaded.source)
    source = read_source(path)
    assert print_program(parse(source, str(path))) == source, f"run: pbrlang fmt {path}"
    assert "@pre" in source  # annotated with the conditions synthesis inferred


def test_render_draws_highway_envs_frames_quietly(tmp_path):
    """`pbrlang run --render` writes highway-env's own frames, one per step and the start,
    and no SDL complaint reaches the terminal where the session has no XDG_RUNTIME_DIR."""
    import os
    import subprocess
    import sys

    from PIL import Image

    env = {k: v for k, v in os.environ.items() if k not in ("XDG_RUNTIME_DIR", "SDL_AUDIODRIVER")}
    gif = tmp_path / "drive.gif"
    done = subprocess.run(
        [sys.executable, "-m", "pbrlang", "run", str(HAND), "--env", "highway-fast",
         "--env-arg", "vehicles=5", "--seed", "0", "--horizon", "3", "--render", str(gif)],
        capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "XDG_RUNTIME_DIR" not in done.stdout + done.stderr
    with Image.open(gif) as im:
        assert im.n_frames == 4 and im.size[0] > 100  # identical frames would be merged into one
        first = im.convert("RGB")
    assert len(first.getcolors(maxcolors=1 << 16) or ()) > 3  # a drawn road and cars, not a blank frame
