"""GymnasiumDomain: a Gymnasium env plus predicate and skill functions as a domain."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from pbrlang.domains.base import PredicateSig, SkillSig
from pbrlang.domains.gymnasium import GymnasiumDomain, GymWorld

sys.path.insert(0, str(Path(__file__).parents[2] / "examples" / "frozenlake"))
import pbrlang_frozenlake as lake  # noqa: E402

sys.path.pop(0)


def test_the_signature_is_read_off_the_functions_and_types():
    d = lake.make_domain()
    sig = d.signature
    assert sig.types == (("Tile", ("hole", "goal")),)
    assert sig.predicates[:2] == (PredicateSig("downIs", ("Tile",)), PredicateSig("rightIs", ("Tile",)))
    assert sig.predicates[2] == PredicateSig("downIsClear")
    assert sig.skills[0] == SkillSig("moveDown") and len(sig.skills) == 4
    assert d.predicate("rightIs") is lake.rightIs and d.skill("moveUp") is lake.moveUp
    assert d.horizon == 100 and "FrozenLake 4x4" in d.describe()


def test_reward_and_done_come_from_the_env_step():
    d = lake.make_domain()
    w = d.reset(0)
    assert isinstance(w, GymWorld) and w.obs == 0 and not w.done
    assert d.skill("moveRight")(w) == 0.0 and w.env.s == 1
    assert d.skill("moveDown")(w) == 0.0 and w.done and w.terminated and not w.truncated  # a hole
    assert d.skill("moveDown")(w) == 0.0 and w.steps == 2  # no step after the end
    w = d.reset(0)
    rewards = [d.skill(s)(w) for s in ("moveDown", "moveDown", "moveRight", "moveDown", "moveRight", "moveRight")]
    assert rewards == [0, 0, 0, 0, 0, 1.0] and w.done and d.is_success(w, sum(rewards))
    assert "\x1b[41mG" in d.render_text(w)  # the agent drawn on the goal


def test_an_env_by_gymnasium_id_with_the_default_copy_and_state():
    def up(world) -> float:
        return world.step(0)

    def right(world) -> float:
        return world.step(1)

    def atStart(world) -> bool:
        return world.obs == 36

    d = GymnasiumDomain("CliffWalking-v1", predicates=[atStart], skills={"up": up, "right": right})
    assert d.horizon == 1000 and d.cycle_keys() is None  # no state hook: no cycle detection
    w = d.reset(3)
    assert atStart(w)
    c = w.copy()  # copy.deepcopy of the env
    d.skill("up")(c)
    assert w.snapshot() != c.snapshot() and atStart(w) and not atStart(c)
    d.skill("up")(w)
    assert w.snapshot() == c.snapshot()
    assert d.reset(3).snapshot() == d.reset(3).snapshot() and d.reset(3).obs == 36
    with pytest.raises(NotImplementedError):
        d.render_text(w)


def test_a_state_hook_turns_on_cycle_detection():
    d = lake.make_domain()
    probe, state = d.cycle_keys()
    w = d.reset(0)
    assert probe(w) == state(w) == (0, False) == w.snapshot()


def _world_only(world) -> bool:
    return True


def test_badly_declared_functions_are_refused_with_their_names():
    def near(world, thing) -> bool:
        return True

    def far(world, thing: "Place") -> bool:
        return True

    def nothing() -> bool:
        return True

    with pytest.raises(ValueError, match="parameter 'thing' of near must be annotated with an object type"):
        GymnasiumDomain("CliffWalking-v1", predicates=[near], skills=[lake.moveUp], types={"Tile": ("goal",)})
    with pytest.raises(ValueError, match=r"parameter 'thing' of far .*\(types: none declared\)"):
        GymnasiumDomain("CliffWalking-v1", predicates=[far], skills=[lake.moveUp])
    with pytest.raises(ValueError, match="nothing takes no world parameter"):
        GymnasiumDomain("CliffWalking-v1", predicates=[nothing], skills=[lake.moveUp])
    with pytest.raises(ValueError, match="_world_only is both a predicate and a skill"):
        GymnasiumDomain("CliffWalking-v1", predicates=[_world_only], skills=[_world_only])
    with pytest.raises(ValueError, match="needs a name"):
        GymnasiumDomain("CliffWalking-v1", predicates=[lambda w: True], skills=[lake.moveUp])


def test_the_examples_task_file_and_program_fit_its_domain(monkeypatch):
    from pbrlang.domains import base
    from pbrlang.lang.loader import load
    from pbrlang.runtime.evaluate import SerialEvaluator
    from pbrlang.synth.task import check_task, load_task

    here = Path(lake.__file__).parent
    base.registered()
    monkeypatch.syspath_prepend(str(here))
    monkeypatch.setattr(base, "_REGISTRY", dict(base._REGISTRY))
    lake.register_domains()  # as the installed plugin's entry point does: the task file names it
    task = load_task(here / "frozenlake.toml")
    check_task(task, lake.make_domain(**task.env_args).signature)
    program = load(here / "frozenlake.pbr").linked()
    assert SerialEvaluator().evaluate(program, lake.make_domain(), range(3)).mean_reward == 1.0
