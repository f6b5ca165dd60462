"""Repairing a library procedure where a later step uses it (pbrlang.synth.repair), on
hand-built MiniGrid cases: the call sites a run records, the postcondition inferred from
them, the repair worlds and their rewards, and Theorem 4.1 on those worlds."""

from pathlib import Path

import pytest

from pbrlang.domains.base import Domain, make
from pbrlang.lang import ast as A
from pbrlang.lang.parser import parse
from pbrlang.runtime.interpreter import run_reference
from pbrlang.runtime.outcome import Budget
from pbrlang.synth import repair as RP
from pbrlang.synth.complete import PBRProg, SearchConfig
from pbrlang.synth.library import Library
from pbrlang.synth.program import from_ast
from pbrlang.synth.rules import run_plain
from pbrlang.synth.task import Task, load_task

AHEAD = """def ahead(o1: Object) {
    while (not present(o1)) {
        if (frontIsClear()) { move(); } else { turnLeft(); }
    }
}
"""
"""A procedure that returns where its object is in front, if its walk gets there."""
CALLER = AHEAD + "ahead(key); pickUp(key);"
SEEDS = range(100_000, 100_030)


def doorkey_with(src: str):
    """DoorKey with ``src``'s procedures as a library, and ``src`` linked."""
    domain = make("minigrid-doorkey")
    prog = parse(src)
    lib = Library(Path("."), {p.name: p for p in prog.procedures}, {p.name: p.name for p in prog.procedures})
    domain.signature = lib.signature(domain.signature)
    domain.library = lib
    return domain, prog


def test_call_sites_record_entries_stuck_runs_and_returns_as_the_interpreter_runs_them():
    domain, prog = doorkey_with(CALLER)
    sites, solved = RP.call_sites(prog, domain, SEEDS, Budget(), {"ahead"})
    assert solved == set()  # picking up the key is not DoorKey's success
    site = sites[("ahead", ("key",))]
    alone = parse(AHEAD + "ahead(key);")
    stuck = {s for s in SEEDS if run_reference(alone, domain, s).status.is_budget}
    assert site.stuck == stuck and 0 < len(stuck) < len(SEEDS)  # some walks never face the key
    assert set(site.entries) == set(SEEDS) and set(site.returns) == set(SEEDS) - stuck
    for seed, states in site.returns.items():
        assert states == [{("present", ("key",)): True, ("leftIs", ("key",)): False, ("rightIs", ("key",)): False}]
    start = domain.reset(SEEDS[0])
    assert site.entries[SEEDS[0]].snapshot() == start.snapshot()  # the call is the first statement


def test_postcondition_is_what_every_return_of_a_solved_run_agrees_on():
    site = RP.Site("f", ("key",))
    site.returns = {1: [{("present", ("key",)): True, ("leftIs", ("key",)): False}],
                    2: [{("present", ("key",)): True, ("leftIs", ("key",)): True}],
                    3: [{("present", ("key",)): False, ("leftIs", ("key",)): True}]}
    assert RP.postcondition(site, {1, 2}) == (("present", ("key",), True),)
    assert RP.postcondition(site, {3}) == (("present", ("key",), False), ("leftIs", ("key",), True))
    assert RP.postcondition(site, {4}) is None  # no solved run returned from it: nothing to learn
    assert RP.postcondition(site, set()) is None
    site.returns[5] = [{("present", ("key",)): False, ("leftIs", ("key",)): True}]
    assert RP.postcondition(site, {1, 5}) is None  # they agree on no literal
    nullary = RP.Site("crossing", ())
    nullary.returns = {1: [{}]}
    assert RP.postcondition(nullary, {1}) is None  # a call without objects has no literals


def repair_worlds():
    domain, prog = doorkey_with(CALLER)
    post = (("present", ("key",), True),)
    return RP.RepairWorlds(make("minigrid-findobject"), {"key": "goal"}, domain, prog, ("ahead", ("key",)), post,
                           {"ahead"})


def test_even_seeds_are_the_procedures_own_task_with_its_objects_bound():
    rw = repair_worlds()
    own = make("minigrid-findobject")
    walk = "while (not present(key)) { if (frontIsClear()) { move(); } else { turnLeft(); } } move();"
    for seed in (0, 2, 10):
        a = run_reference(parse(walk), rw, seed)
        b = run_reference(parse(walk.replace("key", "goal")), own, seed)
        assert (a.status, a.steps, a.reward) == (b.status, b.steps, b.reward)
        assert rw.is_success(a.world, a.reward) == own.is_success(b.world, b.reward)


def test_odd_seeds_start_at_the_call_and_reward_its_postcondition_where_the_run_ends():
    rw = repair_worlds()
    for seed in (1, 3, 5, 7):
        world = rw.reset(seed)
        assert world.post and not RP.holds(world.post, world.world, rw.caller.predicate)
        turn = run_reference(parse("turnLeft(); turnLeft();"), rw, seed)
        met = RP.holds(rw.post, turn.world.world, rw.caller.predicate)
        assert turn.reward == (1.0 if met else 0.0) and rw.is_success(turn.world, turn.reward) == met
    # a world whose run reaches the call only under another seed takes that seed's
    assert rw.entry(1) is not None


def test_the_fast_abstraction_is_the_predicates_bits():
    rw = repair_worlds()
    fast, slow = rw.abstraction(), Domain.abstraction(rw)
    for seed in range(8):
        world = rw.reset(seed)
        for _ in range(12):
            assert fast(world) == slow(world)
            rw.skill("move" if rw.predicate("frontIsClear")(world) else "turnLeft")(world)


SKETCHES = ["while (not present(key)) { ??C1 } ??C2", "??C0 while (frontIsClear()) { ??C1 } ??C2"]


@pytest.mark.parametrize("sketch", SKETCHES)
def test_theorem_4_1_on_repair_worlds(sketch):
    """If sigma, S |> S', sigma', r then <sigma, S'> => sigma', r, on both kinds of world."""
    rw = repair_worlds()
    sig = rw.signature
    mask = (1 << len(sig.ground_predicates())) - 1
    actions = (("move", ()), ("turnLeft", ()), ("turnRight", ()), ("return", ()))
    cfg = SearchConfig(actions=actions, predicate_mask=mask, train_seeds=(0, 1, 2, 3))
    search = PBRProg(rw, from_ast(parse(sketch), sig), cfg)
    for seed_index in range(4):
        prog = search.best
        for choice in (0, 3, 1, 2, 5, 4, 1, 0):
            red = search.reduce(prog, seed_index)
            if red.program is None:
                break
            plain = run_plain(red.program, rw.reset(cfg.train_seeds[seed_index]), search.skills, search.alpha, mask,
                              search.budget.horizon, search.budget.fuel)
            assert plain.world.world.snapshot() == red.world.world.snapshot()
            assert plain.reward == pytest.approx(red.reward, abs=1e-12)
            assert (plain.status, plain.hole, plain.steps) == (red.status, red.hole, red.steps)
            if red.hole is None:
                break
            options = list(search.expansions(red.program, red.hole))
            prog = options[choice % len(options)]


def test_the_repair_task_is_the_origin_in_the_call_sites_objects():
    origin = Task(env="minigrid-findobject", name="findobject", actions=("move", "pickUp(goal)"),
                  predicates=("present(goal)", "frontIsClear"), train_seeds=5, validation_seeds=100,
                  validation_env_args={"size": 10}, library="lib", procedures=("x",))
    t = RP._repair_task(origin, ("key",), ("goal",))
    assert t.actions == ("move", "pickUp(key)") and t.predicates == ("present(key)", "frontIsClear")
    assert (t.train_seeds, t.validation_seeds, t.validation_env_args) == (10, 200, {})
    assert t.library is None and t.procedures == () and t.name == "findobject-repair"


def test_repairs_reads_the_header_of_a_repaired_procedure(tmp_path):
    (tmp_path / "f.pbr").write_text("// call: f(goal)\ndef f(o1: Object) { move(); }\n")
    (tmp_path / "f_doorkey.pbr").write_text("// f_doorkey: repair of f\n// repair of: f\n"
                                            "// call: f_doorkey(goal)\ndef f_doorkey(o1: Object) { move(); }\n")
    from pbrlang.synth.library import load_library

    lib = load_library(tmp_path, make("minigrid-doorkey").signature)
    assert RP.repairs(lib) == {"f_doorkey": "f"}


def test_a_curriculum_step_is_offered_the_repairs_of_the_procedures_it_is_offered(tmp_path):
    from pbrlang.synth.curriculum import _with_library, load_curriculum

    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "f.pbr").write_text("// call: f(goal)\ndef f(o1: Object) { move(); }\n")
    (lib / "g.pbr").write_text("// call: g(goal)\ndef g(o1: Object) { move(); }\n")
    (lib / "f_doorkey.pbr").write_text("// repair of: f\n// call: f_doorkey(goal)\ndef f_doorkey(o1: Object) { move(); }\n")
    (tmp_path / "step.toml").write_text('env = "minigrid-doorkey"\nname = "step"\nactions = ["move"]\n'
                                        'predicates = ["present(key)"]\nprocedures = ["f"]\n')
    task = _with_library(load_task(tmp_path / "step.toml"), lib, make("minigrid-doorkey"))
    assert {a for a in task.actions if a != "move"} == {"f(key)", "f_doorkey(key)"}
    cur = tmp_path / "cur.toml"
    cur.write_text('curriculum = ["step.toml"]\nlibrary = "lib"\nrepair = true\n')
    assert load_curriculum(cur).repair
    cur.write_text('curriculum = ["step.toml"]\nlibrary = "lib"\n')
    assert not load_curriculum(cur).repair
