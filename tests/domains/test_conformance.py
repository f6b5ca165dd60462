"""Every registered domain keeps the Domain contract (and so does the example plugin).

Parametrized over ``registered()`` plus the FrozenLake example of
docs/domains/writing-a-domain.md, registered for each test only: deterministic reset,
independent copies, the fast abstraction equal to ``Domain.abstraction``, a signature
whose every entry resolves, a rebuild from id and env args, ``pbrlang envs --show``,
a docs page, and ``check_env`` for Gymnasium ids.  Few seeds and short walks keep it fast.
"""

from __future__ import annotations

import pickle
import random
import re
import sys
import warnings
from pathlib import Path
from unittest import mock

import pytest

from pbrlang.domains import base
from pbrlang.domains.base import Domain, make, registered

ROOT = Path(__file__).parents[2]
EXAMPLE = ROOT / "examples" / "frozenlake"
SEEDS = (0, 1)
WALK = 30


def _example_specs() -> list[base.DomainSpec]:
    """The example plugin's registrations, taken without touching the real registry."""
    sys.path.insert(0, str(EXAMPLE))
    try:
        import pbrlang_frozenlake
    finally:
        sys.path.remove(str(EXAMPLE))
    registered()
    with mock.patch.dict(base._REGISTRY, clear=True):
        pbrlang_frozenlake.register_domains()
        return list(base._REGISTRY.values())


EXAMPLES = _example_specs()
SPECS = registered() + EXAMPLES
IDS = [s.id for s in SPECS]


@pytest.fixture(params=SPECS, ids=IDS)
def spec(request, monkeypatch) -> base.DomainSpec:
    s = request.param
    if s in EXAMPLES:
        monkeypatch.syspath_prepend(str(EXAMPLE))
        monkeypatch.setitem(base._REGISTRY, s.id, s)
    return s


def _walk(domain: Domain, world, rng: random.Random, n: int = WALK) -> list[tuple[str, tuple]]:
    """Run ``n`` random ground skills (fewer if the episode ends); returns them."""
    skills = domain.signature.ground_skills()
    done = []
    for _ in range(n):
        if world.done:
            break
        name, args = rng.choice(skills)
        domain.skill(name)(world, *args)
        done.append((name, args))
    return done


def _replay(domain: Domain, world, calls) -> None:
    for name, args in calls:
        if world.done:
            break
        domain.skill(name)(world, *args)


def test_reset_is_deterministic_and_independent_of_history(spec):
    d = make(spec.id)
    for seed in SEEDS:
        first = d.reset(seed).snapshot()
        w = d.reset(seed)
        _walk(d, w, random.Random(seed))
        assert d.reset(seed).snapshot() == first
        assert make(spec.id).reset(seed).snapshot() == first


def test_copies_are_independent(spec):
    d = make(spec.id)
    rng = random.Random(spec.id)
    for seed in SEEDS:
        w = d.reset(seed)
        _walk(d, w, rng, WALK // 3)
        before = w.snapshot()
        c = w.copy()
        assert c.snapshot() == before
        calls = _walk(d, c, rng)
        assert w.snapshot() == before, "running a copy changed the original"
        _replay(d, w, calls)
        assert w.snapshot() == c.snapshot(), "the same skills from the copy point gave other states"


def test_fast_abstraction_equals_the_generic_one(spec):
    d = make(spec.id)
    fast, generic = d.abstraction(), Domain.abstraction(d)
    rng = random.Random(spec.id)
    skills = d.signature.ground_skills()
    for seed in SEEDS:
        w = d.reset(seed)
        for _ in range(WALK):
            assert fast(w) == generic(w)
            if w.done:
                break
            name, args = rng.choice(skills)
            d.skill(name)(w, *args)


def test_every_signature_entry_resolves(spec):
    d = make(spec.id)
    sig = d.signature
    assert sig.predicates and sig.skills
    w = d.reset(SEEDS[0])
    for name, args in sig.ground_predicates():
        assert isinstance(d.predicate(name)(w, *args), bool)
    for s in sig.skills:
        assert callable(d.skill(s.name))
    for name in ("noSuchName",):
        with pytest.raises(KeyError):
            d.predicate(name)
        with pytest.raises(KeyError):
            d.skill(name)


def test_rebuilds_from_id_and_env_args(spec):
    """What a worker process does: the pickled spec and env args give the same worlds."""
    d = make(spec.id)
    assert d.id == spec.id
    s, args = pickle.loads(pickle.dumps((base.spec(d.id), d.env_args)))
    assert s == spec
    again = make(s.id, **args)
    for seed in SEEDS:
        assert again.reset(seed).snapshot() == d.reset(seed).snapshot()
    assert again.signature == d.signature and again.horizon == d.horizon


def test_envs_show_prints_a_signature_that_parses(spec, capsys):
    from pbrlang.cli import main
    from pbrlang.lang.parser import parse

    assert main(["envs", "--show", spec.id]) == 0
    text = capsys.readouterr().out
    assert text.startswith(f"// {spec.id}")
    parse(text)


def _documented() -> str:
    return "\n".join(p.read_text() for p in sorted((ROOT / "docs" / "domains").glob("*.md")))


def test_every_id_is_documented(spec):
    assert re.search(rf"(?<![\w/-]){re.escape(spec.id)}(?![\w-])", _documented()), \
        f"{spec.id} is on no page of docs/domains/"


GYM_SPECS = [s for s in SPECS if s.gym_id]


@pytest.mark.parametrize("s", GYM_SPECS, ids=[s.gym_id for s in GYM_SPECS])
def test_gymnasium_ids_pass_check_env(s):
    import gymnasium
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make(s.gym_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker should have nothing to warn about
        check_env(env.unwrapped, skip_render_check=False)
    assert env.unwrapped.task_id == s.id


ALIASES = base.aliases()


@pytest.mark.parametrize("a", ALIASES, ids=[a.id for a in ALIASES])
def test_an_alias_makes_the_stock_environment(a):
    """A stock MiniGrid id gives MiniGrid's own worlds; a pbrlang Gymnasium id its domain."""
    import gymnasium

    d = make(a.id)
    assert d.id == a.domain and d.env_args == a.env_args
    if a.id.startswith(base.spec(a.domain).gym_id or "\0"):
        assert gymnasium.make(a.id).unwrapped.task_id == a.domain
        return
    import minigrid  # noqa: F401  (registers MiniGrid's ids)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # MiniGrid's older versions of an id
        stock = gymnasium.make(a.id).unwrapped
    for seed in SEEDS:
        stock.reset(seed=seed)
        env = d.reset(seed).env
        assert (env.grid.encode() == stock.grid.encode()).all()
        assert tuple(env.agent_pos) == tuple(stock.agent_pos) and env.agent_dir == stock.agent_dir
        assert env.max_steps == stock.max_steps
