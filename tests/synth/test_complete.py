"""Algorithm 1 (PBR_Prog): the paper's FourCorners walk-through, budgets, determinism."""

from pathlib import Path

from pbrlang.domains.base import make
from pbrlang.lang.parser import parse
from pbrlang.synth import driver
from pbrlang.synth.complete import PBRProg
from pbrlang.synth.program import finalize, to_ast
from pbrlang.synth.task import Task

PAPER = Path(__file__).parents[1] / "data" / "paper"
SKETCH = "while (not present(marker)) { ??C1 } ??C2"  # eq. 8


def fourcorners(**kw):
    return Task(env="karel-fourcorners", sketch=SKETCH, name="fourcorners", **kw)


def search(task, seed=0):
    domain = make(task.env)
    return domain, PBRProg(domain, driver.sketch_program(task.sketch, domain), driver.configure(task, domain, seed))


def test_walkthrough_finds_fig15_and_fig26():
    """Examples 1-4 (Figs. 10-15): from eq. 8 PBR_Prog finds the program of Fig. 15."""
    domain, s = search(fourcorners())
    res = s.run(time_budget=60)
    assert res.status == "solved" and res.train_reward == 1.0 and res.seeds_solved == 5
    found = to_ast(res.program, domain.signature, annotations=False)
    assert found == parse((PAPER / "fig15_fourcorners_merged.pbr").read_text())  # ??C2 never reached
    final = to_ast(finalize(res.program.body), domain.signature, annotations=False)
    assert final == parse((PAPER / "fig26_fourcorners.pbr").read_text())
    # the merged conditional carries the annotations the rules inferred (Figs. 12-14)
    loop = res.program.body[0]
    branch, move = loop.body
    put, turn = branch.then
    assert put.name == "put" and not put.pre.holds(0b0001)  # put only where the front is blocked
    assert move.pre is not None and move.post is not None


def test_same_seed_same_program_and_numbers():
    a = driver.synthesize(fourcorners(time_budget_s=30, eval_seeds=20), make("karel-fourcorners"), SKETCH, seed=3)
    b = driver.synthesize(fourcorners(time_budget_s=30, eval_seeds=20), make("karel-fourcorners"), SKETCH, seed=3)
    assert a.program_text == b.program_text and a.annotated_text == b.annotated_text
    for key in ("candidates", "simulator_steps", "train_reward", "eval_reward", "seeds_solved"):
        assert a.record[key] == b.record[key]


def test_candidate_budget_stops_with_the_best_so_far():
    domain, s = search(Task(env="karel-harvester", sketch="while (frontIsClear()) { ??C1 } ??C2", name="h"))
    res = s.run(max_candidates=40)
    assert res.status == "budget" and s.stats.candidates >= 40 and s.stats.candidates < 40 + 8
    # resuming continues the same queue
    before = s.stats.candidates
    s.run(max_candidates=20)
    assert s.stats.candidates >= before + 20


def test_nontermination_penalty_ranks_looping_programs_lower():
    domain, s = search(fourcorners(nontermination_penalty=0.5))
    loop = driver.sketch_program("while (not present(marker)) { pickUp(marker); }", domain)  # a no-op, forever
    assert s.evaluate(loop) == -0.5


def test_action_noop_prunes_an_enumerated_action_that_does_nothing():
    """ACTION-NOOP: ``pickUp(marker)`` where there is no marker changes nothing: pruned."""
    domain, s = search(fourcorners())
    noop = driver.sketch_program("pickUp(marker); ??C1", domain)
    assert s.reduce(noop, 0).program is None
    s.noop_state = None  # prune_noops off
    assert s.reduce(noop, 0).program is not None
    turn = driver.sketch_program("turnLeft(); ??C1", domain)
    assert s.reduce(turn, 0).program is not None


def test_action_noop_keeps_an_action_if_merge_may_merge():
    """A ``move()`` into the wall of a corner, last in a pending conditional's body and
    also after the conditional, is the branch rejoining the main path (IF-MERGE): kept.
    (CleanHouse's wall follower is derived through such a candidate.)"""
    from pbrlang.synth.program import Act, Hole, If, Program

    domain, s = search(fourcorners())  # the agent starts at (10, 2) facing East
    to_corner = (Act("turnLeft"), Act("turnLeft"), Act("move"))  # (10, 1), facing the west wall

    def program(after: str) -> Program:
        branch = If((0, False), (Act("turnLeft"), Act("move"), Hole(4)), (), True, ((0, False),))
        return Program(to_corner + (branch, Act(after)), 5)  # turnLeft faces the south wall

    kept = s.reduce(program("move"), 0)
    assert kept.program is not None and kept.hole == 4
    assert s.reduce(program("turnRight"), 0).program is None  # no merge point: ACTION-NOOP prunes
    _, strict = search(fourcorners(noop_keeps_merges=False))  # the task key that turns it off
    assert strict.reduce(program("move"), 0).program is None


def test_close_solved_ends_a_program_at_a_hole_reached_after_its_seed_is_solved():
    domain, s = search(fourcorners())
    walk = "while (frontIsClear()) { move(); } turnLeft(); while (frontIsClear()) { move(); } put(marker);"
    assert s.plain(driver.sketch_program(walk, domain), 0).reward == 0.25  # a corner marker: a quarter
    s.config.threshold = 0.25
    closed = s.reduce(driver.sketch_program(walk + " ??C1", domain), 0)
    assert not closed.partial and closed.reward == 0.25 and closed.program.body[-1].name == "put"
    s.config.close_solved = False
    assert s.reduce(driver.sketch_program(walk + " ??C1", domain), 0).partial


def test_return_merge_ends_a_solved_branch_at_the_return_after_it():
    """Closing a solved hole in a pending conditional's body with ``skip`` finds no merge
    point before a ``return`` (IF-MERGE-FAIL); with ``return_merge`` the branch rejoins
    at that return, and the program ends where the seed is solved."""
    from pbrlang.synth.program import Act, Hole, If, Program

    domain, s = search(fourcorners(threshold=0.25))
    walk = driver.sketch_program("while (frontIsClear()) { move(); } turnLeft(); while (frontIsClear()) { move(); }",
                                 domain).body  # to a corner, facing its wall
    branch = If((0, False), (Act("put", ("marker",)), Hole(1)), (), True, ((0, False),))  # not frontIsClear()
    program = Program(walk + (branch, Act("return")), 2)
    assert s.plain(Program(walk + (Act("put", ("marker",)),), 2), 0).reward == 0.25  # a corner marker: solved
    assert s.reduce(program, 0).program is None  # pruned: put(marker) has nothing to rejoin
    _, s = search(fourcorners(threshold=0.25, return_merge=True))
    red = s.reduce(program, 0)
    assert not red.partial and red.reward == 0.25
    merged, ret = red.program.body[len(walk):]
    assert type(merged) is If and not merged.pending and [a.name for a in merged.then] == ["put"]
    assert merged.orelse == () and ret.name == "return" and ret.pre is not None
    plain = s.plain(red.program, 0)  # Theorem 4.1 for the rewritten program
    assert (plain.reward, plain.status, plain.steps) == (red.reward, red.status, red.steps)


def test_validation_seeds_supply_counterexamples():
    task = Task(env="karel-stairclimber", sketch="??C1", name="s", validation_seeds=5)
    domain, s = search(task)
    s.best = driver.sketch_program("turnLeft(); move(); turnRight(); move();", domain)
    solved = {seed for seed, _ in s.validation if s._reward(s.plain_seed(seed)) >= 1.0}
    expected = next(seed for seed, _ in list(s.validation) if seed not in solved)
    assert s._counterexample() == (expected, 0)
    assert (expected, 0) not in s.validation  # each validation seed is used once


def test_validation_envs_add_worlds_of_other_domains_after_the_tasks_own():
    """``validation_envs``: each listed domain adds the validation seeds' worlds, checked
    after the task's own; a counterexample there trains in that domain's world."""
    task = Task(env="karel-stairclimber", sketch="??C1", name="s", validation_seeds=3, validation_envs=("karel-maze",))
    domain, s = search(task)
    own = [seed for seed, _ in s.validation[:3]]
    assert s.validation == [(seed, 0) for seed in own] + [(seed, 1) for seed in own]
    assert s.validation_domains[1][0].id == "karel-maze"
    s.best = driver.sketch_program("turnLeft(); move(); turnRight(); move();", domain)
    s.validation = s.validation[3:]  # as if the task's own worlds had all passed
    s.per_seed = lambda program: [1.0] * len(s.seeds)
    s.i = n = len(s.seeds)
    s._advance()
    assert s.seeds[n] == own[0] and s.seed_domains[n][0].id == "karel-maze" and s.i == n
    maze = make("karel-maze")
    assert domain.render_text(s._start(n)[0]) == maze.render_text(maze.reset(own[0]))
    assert domain.render_text(s._start(0)[0]) != maze.render_text(maze.reset(s.seeds[0]))


def _search_trace(task_file: str, seed: int, budget: int, **config):
    import dataclasses

    from pbrlang.synth.task import load_task

    task = load_task(Path(__file__).parents[2] / "tasks" / "karel" / f"{task_file}.toml")
    domain = make(task.env, **task.env_args)
    cfg = dataclasses.replace(driver.configure(task, domain, seed), **config)
    s = PBRProg(domain, driver.sketch_program(task.sketch, domain), cfg)
    res = s.run(max_candidates=budget)
    return res.status, res.program, res.train_reward, s.stats.candidates, s.stats.duplicates, len(s.queue), \
        sorted(e[:3] for e in s.queue)


def test_resumed_eval_and_cycle_skipping_give_the_reference_search():
    """EVAL from parents' stopped runs and skipped loop cycles change nothing but speed:
    the same queue (priorities, order), the same program, the same counts."""
    for task, seed, budget in (("cleanhouse", 0, 3000), ("harvester", 1, 2000), ("maze", 2, 2000), ("topoff", 0, 2000)):
        fast = _search_trace(task, seed, budget)
        reference = _search_trace(task, seed, budget, resume_eval=False, skip_cycles=False)
        assert fast == reference, task


def test_search_pauses_the_cyclic_collector_and_restores_it():
    import gc

    domain, s = search(fourcorners())
    seen = []
    s.run(max_candidates=50, progress=lambda _: seen.append(gc.isenabled()))
    assert seen and not any(seen) and gc.isenabled()


def test_validation_worlds_can_be_larger_than_training_worlds():
    """A counterexample from a validation world joins the training seeds with its own size."""
    from pbrlang.synth.task import load_task

    task = load_task(Path(__file__).parents[2] / "tasks" / "karel" / "harvester.toml")
    assert task.validation_env_args == {"size": 12}
    domain = make(task.env)
    s = PBRProg(domain, driver.sketch_program(task.sketch, domain), driver.configure(task, domain, 0))
    validation, budget = s.validation_domains[0]
    assert len(s.validation_domains) == 1 and validation.env_args["size"] == 12 and budget.horizon > s.budget.horizon
    s.best = driver.sketch_program("while (frontIsClear()) { pickUp(marker); move(); }", domain)
    s.per_seed = lambda program: [1.0] * len(s.seeds)  # as if it solved every training seed
    s.i = len(s.seeds)
    s._advance()  # lines 4-7: the validation worlds supply a counterexample
    extra = s.seed_domains[5:]
    assert len(extra) == 1 and extra[0][0] is validation and s.i == 5
    assert s._start(5)[0].height == 12 and s._start(0)[0].height == 8


def test_finalize_writes_an_empty_then_branch_as_a_negated_condition():
    from pbrlang.synth.program import Act, If, Skip

    turn = Act("turnLeft", ())
    out = finalize((If((2, False), (Skip(),), (turn,)), Act("move", ())))
    assert out[0].cond == (2, True) and out[0].then == (turn,) and out[0].orelse == ()
    assert finalize((If((2, False), (Skip(),), ()),)) == ()  # nothing on either branch: gone


def test_action_noop_prunes_an_enumerated_action_that_undoes_the_one_before():
    domain, s = search(fourcorners())
    assert s.reduce(driver.sketch_program("turnLeft(); turnRight(); ??C1", domain), 0).program is None
    assert s.reduce(driver.sketch_program("turnLeft(); turnLeft(); ??C1", domain), 0).program is not None


def test_finalize_drops_a_loop_whose_body_was_never_reached():
    from pbrlang.synth.program import Act, Hole, While

    assert finalize((While((2, True), (Hole(0),)), Act("move", ()))) == (Act("move", ()),)


def test_restarts_search_afresh_with_doubling_candidate_budgets():
    """``restart_candidates``: an unsolved attempt gives way to a fresh search from other
    training seeds with twice the candidates; the record lists the attempts, and the same
    run seed gives the same attempts and program."""
    task = fourcorners(restart_candidates=4, time_budget_s=60, eval_seeds=10)
    runs = [driver.synthesize(task, make("karel-fourcorners"), SKETCH, seed=2) for _ in range(2)]
    rec = runs[0].record
    attempts = rec["attempts"]
    assert [a["seed"] for a in attempts] == [2 + driver.RESTART_STRIDE * k for k in range(len(attempts))]
    assert len(attempts) > 1 and all(a["status"] == "budget" for a in attempts[:-1])
    assert attempts[-1]["status"] == "solved" == rec["status"]
    assert all(a["candidates"] < 4 << k + 1 for k, a in enumerate(attempts))  # within a batch of its limit
    assert rec["candidates"] == sum(a["candidates"] for a in attempts)
    assert rec["train_seeds"] == list(driver.train_seeds(task, attempts[-1]["seed"]))
    n = len(attempts) - 1
    assert driver.attempts_text(rec) == f" after {n} restarts (seeds {', '.join(str(a['seed']) for a in attempts)})"
    def untimed(r):
        return [{k: v for k, v in a.items() if k != "search_time_s"} for a in r.record["attempts"]]

    assert untimed(runs[1]) == untimed(runs[0]) and runs[1].program_text == runs[0].program_text
    # restart_growth = 1: every attempt gets the same limit (here too small: the time budget ends it)
    flat = driver.synthesize(fourcorners(restart_candidates=8, restart_growth=1, time_budget_s=2, eval_seeds=10),
                             make("karel-fourcorners"), SKETCH, seed=2).record
    assert flat["status"] == "budget" and len(flat["attempts"]) > 5
    *full, last = flat["attempts"]  # the time budget may cut the last one short
    assert all(8 <= a["candidates"] < 16 for a in full) and last["candidates"] < 16
    plain = driver.synthesize(fourcorners(time_budget_s=60, eval_seeds=10), make("karel-fourcorners"), SKETCH, seed=2)
    assert "attempts" not in plain.record and plain.record["status"] == "solved"
    assert driver.attempts_text(plain.record) == ""


def test_luby_restarts_give_attempts_luby_multiples_of_the_unit():
    """``restart_schedule = "luby"``: attempt k gets ``luby(k + 1)`` times
    ``restart_candidates`` (1, 1, 2, 1, 1, 2, 4, ...: the sequence so far, repeated, then
    twice its last term), and the run is reproducible."""
    assert [driver.luby(i) for i in range(1, 16)] == [1, 1, 2, 1, 1, 2, 4, 1, 1, 2, 1, 1, 2, 4, 8]
    assert all(driver.luby(2 ** k - 1) == 2 ** (k - 1) for k in range(1, 12))
    luby = fourcorners(restart_candidates=6, restart_schedule="luby")
    assert [driver.attempt_limit(luby, k) for k in range(7)] == [6, 6, 12, 6, 6, 12, 24]
    assert [driver.attempt_limit(fourcorners(restart_candidates=6), k) for k in range(3)] == [6, 12, 24]
    task = fourcorners(restart_candidates=6, restart_schedule="luby", time_budget_s=3, eval_seeds=10)
    runs = [driver.synthesize(task, make("karel-fourcorners"), SKETCH, seed=2).record for _ in range(2)]
    *full, _ = runs[0]["attempts"]  # the time budget may cut the last one short
    assert len(full) >= 3
    assert all(driver.attempt_limit(task, k) <= a["candidates"] < driver.attempt_limit(task, k) + 8
               for k, a in enumerate(full))

    def untimed(r):
        return [{k: v for k, v in a.items() if k != "search_time_s"} for a in r["attempts"]]

    n = min(len(runs[0]["attempts"]), len(runs[1]["attempts"])) - 1
    assert untimed(runs[0])[:n] == untimed(runs[1])[:n]


def test_plain_pass_moves_on_from_seeds_the_plain_run_solves():
    """``plain_pass``: the program of Fig. 15 solves every seed by the plain semantics,
    though REDUCE on it adds a conditional where a loop round meets a new state; lines
    4-7 then move on instead of searching there."""
    text = "while (not present(marker)) { if (not frontIsClear()) { put(marker); turnLeft(); } move(); }"
    for plain_pass, solved in ((False, False), (True, True)):
        domain, s = search(fourcorners(plain_pass=plain_pass))
        s.best = driver.sketch_program(text, domain)
        assert s.reduce(s.best, 0).partial  # ACTION-LAZYBRANCH on the first seed already
        s._advance()
        assert s.solved is solved and s.i == (len(s.seeds) if solved else 0)
        assert (len(s.queue) == 0) is solved  # without it the conditional's program is queued


def test_a_program_is_accepted_only_if_it_passes_every_validation_seed():
    """Validation seeds an earlier best program passed are checked again once the pool
    is used up: the accepted program passes all of them."""
    task = Task(env="karel-stairclimber", sketch="??C1", name="s", validation_seeds=6)
    domain, s = search(task)
    s.best = driver.sketch_program("turnLeft(); move(); turnRight(); move();", domain)
    fails = {seed for seed, _ in s.validation if s._reward(s.plain_seed(seed)) < 1.0}
    first = next(seed for seed, _ in s.validation if seed in fails)
    s.passed = [item for item in s.validation if item[0] != first]  # as if an earlier program passed them
    s.validation = [(first, 0)]
    assert s._counterexample() == (first, 0)
    again = s._counterexample()  # the pool is empty: the earlier passes are checked again
    assert again is not None and again[0] in fails and again not in s.passed
    s.best = driver.sketch_program("while (not present(marker)) { turnLeft(); move(); turnRight(); move(); }", domain)
    while (item := s._counterexample()) is not None:
        assert s._reward(s.plain_seed(*item)) < 1.0
    assert s.validation == [] and all(s._reward(s.plain_seed(*item)) >= 1.0 for item in s.passed)
