"""The reward-honest MiniGrid curriculum (``tasks/minigrid/curriculum.toml``): every step, and
every world it is validated in, is one of the paper's environments, started and rewarded as
MiniGrid does, and varied only through that environment's own env args."""

import re
from pathlib import Path

from pbrlang.domains.base import make
from pbrlang.domains.minigrid.domain import MiniGridTask
from pbrlang.domains.minigrid.tasks import PAPER_ENVS
from pbrlang.synth.curriculum import load_curriculum, procedure_name
from pbrlang.synth.task import load_task

TASKS = Path(__file__).parents[2] / "tasks" / "minigrid"
HEADLINE = TASKS / "curriculum.toml"


def foreign_envs(curriculum: Path) -> list[str]:
    """``step: env id`` for each world a curriculum's steps search or validate in whose
    reward or start state is not one of the paper's environments."""
    out = []
    for file in load_curriculum(curriculum).tasks:
        task = load_task(file)
        for env in (task.env, *task.validation_envs):
            if env not in PAPER_ENVS or type(make(env)) is not PAPER_ENVS[env]:
                out.append(f"{task.name}: {env}")
    return out


def test_the_headline_curriculum_uses_only_the_papers_environments():
    assert foreign_envs(HEADLINE) == []


def test_a_step_written_for_a_subgoal_is_caught():
    foreign = foreign_envs(TASKS / "curriculum-handwritten.toml")
    assert {"doorkey-key: minigrid-doorkey-key", "multiroom-open: minigrid-multiroom-open",
            "lockedroom-look: minigrid-lockedroom-look", "doorkey-door: minigrid-unlockpickup-door"} <= set(foreign)
    assert not any(f.startswith(("findobject:", "doorkey:", "lockedroom:")) for f in foreign)


def test_the_papers_environments_start_and_reward_as_minigrid_does():
    for env_id, cls in PAPER_ENVS.items():
        assert cls.SUBGOAL is None and cls.prepare is MiniGridTask.prepare, env_id
        dom = make(env_id)
        for seed in (0, 7):
            world = dom.reset(seed)
            env = dom.make_env(**dom.settings)
            env.reset(seed=seed)
            assert world.subgoal is None
            assert (world.env.grid.encode() == env.grid.encode()).all(), (env_id, seed)
            assert (tuple(world.env.agent_pos), world.env.agent_dir) == (tuple(env.agent_pos), env.agent_dir)


def test_open_multiroom_is_not_a_papers_environment():
    """Its start opens every door: a start state written for a sub-goal."""
    assert "minigrid-multiroom-open" not in PAPER_ENVS
    world = make("minigrid-multiroom-open").reset(0)
    assert all(o.is_open for o in world.env.grid.grid if o is not None and o.type == "door")


def objects(task) -> set[str]:
    """The objects a step's actions and predicates name (walls and lava are only avoided)."""
    named = {m for call in (*task.actions, *task.predicates) for m in re.findall(r"\((\w+)\)", call)}
    return named - {"wall", "lava"}


def test_headline_steps_vary_env_args_only_and_rank_by_objects():
    tasks = [load_task(f) for f in load_curriculum(HEADLINE).tasks]
    for task in tasks:
        assert set(task.env_args) <= set(PAPER_ENVS[task.env].ARGS), task.name
        assert set(task.validation_env_args) <= set(PAPER_ENVS[task.env].ARGS), task.name
    counts = [len(objects(t)) for t in tasks]
    assert counts == sorted(counts) and counts[0] == 1
    assert {t.env for t in tasks} == set(PAPER_ENVS)


def test_each_step_is_offered_the_procedures_of_the_steps_with_fewer_objects():
    """One rule for every step, rather than a choice per task."""
    tasks = [load_task(f) for f in load_curriculum(HEADLINE).tasks]
    for task in tasks:
        fewer = [procedure_name(t) for t in tasks if len(objects(t)) < len(objects(task))]
        assert list(task.procedures) == fewer, task.name


def test_recorded_solved_steps_solve_their_tasks():
    """results/minigrid-honest: each step recorded as solved (1.0 over 5000 evaluation seeds)
    scores 1.0 on the first 200 of them, linked against its trial's library."""
    import json

    from tests.cli.test_cli import pbr

    results = Path(__file__).parents[2] / "results" / "minigrid-honest"
    checked = 0
    for record in sorted(results.glob("trial*.json")):
        trial = results / record.stem
        for step in json.loads(record.read_text())["steps"]:
            if step["status"] != "solved":
                continue
            out = pbr("run", trial / f"{step['task']}.pbr", "--env", step["env"], "--lib", trial / "lib",
                      "--seeds", "200", "--json", "--no-episodes")
            assert out.returncode == 0, out.stderr
            assert step["eval_reward"] == 1.0 and json.loads(out.stdout)["mean_reward"] == 1.0, (record.stem, step["task"])
            checked += 1
    assert checked >= 7
