"""PBR_Sket (MCTS over loop sketches): UCT, resumed leaf searches, determinism, pools."""

import itertools
import math

from pbrlang.domains.base import make
from pbrlang.parallel import PoolLeaves
from pbrlang.synth import driver
from pbrlang.synth.leaves import LeafWorker, SerialLeaves
from pbrlang.synth.mcts import Node, PBRSket
from pbrlang.synth.sketch import ROOT, expand, nearest_leaf
from pbrlang.synth.task import Task

TASK = Task(env="karel-fourcorners", name="fourcorners", predicates=("frontIsClear", "leftIsClear", "present(marker)"))


def setup(task=TASK, seed=0):
    domain = make(task.env)
    config = driver.configure(task, domain, seed)
    return domain, config, driver.sket_config(task, config, domain)


def test_uct_formula():
    _, _, sk = setup()
    n = Node(ROOT, None, sk)
    assert n.uct(10, 0.5) == math.inf  # unvisited first
    n.visits, n.total = 4, 2.0
    assert math.isclose(n.uct(10, 0.5), 0.5 + 2 * 0.5 * math.sqrt(2 * math.log(10) / 4))
    n.virtual = 1  # a pending simulation counts as a visit with reward 0
    assert math.isclose(n.uct(10, 0.5), 2.0 / 5 + 2 * 0.5 * math.sqrt(2 * math.log(10) / 5))


def test_max_backup_keeps_the_best_q_of_a_subtree():
    """With ``backup = "max"`` R_u is the best q backed up through u, not the mean."""
    import dataclasses

    _, _, sk = setup()
    search = PBRSket(None, dataclasses.replace(sk, backup="max"))
    child = Node(expand(ROOT, None), search.root, search.config)
    search.root.children.append(child)
    for q in (0.9, 0.1, 0.2):
        child.virtual += 1
        search.root.virtual += 1
        search.backpropagate(child, q, dead=False)
    assert child.visits == 3 and child.best == 0.9 and search.root.best == 0.9
    explore = 2 * 0.5 * math.sqrt(2 * math.log(3) / 3)
    assert math.isclose(child.uct(3, 0.5, "max"), 0.9 + explore)
    assert math.isclose(child.uct(3, 0.5, "mean"), 0.4 + explore)
    low = Node(expand(ROOT, None), search.root, search.config)  # q below 0 (penalties) stays below 0
    low.virtual += 1
    search.root.virtual += 1
    assert math.isclose(low.uct(3, 0.5, "max"), 2 * 0.5 * math.sqrt(2 * math.log(3)))  # pending only: 0
    search.backpropagate(low, -0.3, dead=False)
    assert low.best == -0.3 and math.isclose(low.uct(3, 0.5, "max"), -0.3 + 2 * 0.5 * math.sqrt(2 * math.log(3)))


def test_mcts_solves_fourcorners_and_reports_sketch():
    domain, config, sk = setup()
    search = PBRSket(SerialLeaves(TASK.env, {}, config, domain=domain), sk)
    r = search.run(time_budget=60)
    assert r.status == "solved" and r.best.quality == 1.0
    assert r.stats.iterations >= 1 and r.tree_size >= 2 and r.stats.leaves >= 1
    # the root's children follow the productions: ??C first, then one loop per condition
    assert search.root.children[0].sketch == expand(ROOT, None)


def test_leaf_search_resumes_its_queue():
    domain, config, _ = setup()
    leaves = SerialLeaves(TASK.env, {}, config, domain=domain)
    leaf = nearest_leaf(expand(ROOT, (0, True)))
    first = leaves.simulate([(leaf, 50)])[0]
    search = leaves.searches[leaf]
    queued = len(search.queue)
    second = leaves.simulate([(leaf, 50)])[0]
    assert leaves.searches[leaf] is search and queued > 0
    assert second.stats.candidates > first.stats.candidates >= 50
    assert second.seeds_solved == min(search.i, len(search.seeds))  # what the run record reports


def test_same_seed_same_program_with_any_worker_count(tmp_path):
    task = Task(env="karel-fourcorners", name="fc", eval_seeds=20, time_budget_s=60)
    domain = make(task.env)
    a = driver.synthesize(task, domain, None, seed=1, method="pbr", workers=1).record
    b = driver.synthesize(task, domain, None, seed=1, method="pbr", workers=2).record
    assert a["program"] == b["program"] and a["sketch_found"] == b["sketch_found"]
    assert a["candidates"] == b["candidates"] and a["mcts_iterations"] == b["mcts_iterations"]


def test_pool_leaves_match_serial():
    domain, config, _ = setup()
    leaves = [nearest_leaf(expand(ROOT, c)) for c in ((0, True), (3, False), (1, True))]
    serial = SerialLeaves(TASK.env, {}, config, domain=domain).simulate([(x, 80) for x in leaves])
    pool = PoolLeaves(TASK.env, {}, config, "prog", workers=2)
    try:
        got = pool.simulate([(x, 80) for x in leaves])
        again = pool.simulate([(leaves[0], 80)])  # resumed in the same worker
    finally:
        pool.close()
    assert [(r.quality, r.status, r.program, r.stats.candidates) for r in got] == [
        (r.quality, r.status, r.program, r.stats.candidates) for r in serial
    ]
    assert again[0].stats.candidates > got[0].stats.candidates


def test_leaf_worker_reports_are_the_serial_ones_however_often_it_is_stopped():
    """Simulations run ahead (or as a copy of another worker's leaf), stopped between
    queue entries after 1, 2, 3, ... checks and resumed, give exactly the reports of
    simulations run when asked for."""
    domain, config, _ = setup()
    leaves = [nearest_leaf(expand(ROOT, c)) for c in ((0, True), (0, False))]  # neither solves soon
    asks = [leaves[0], leaves[1], leaves[0], leaves[0], leaves[1], leaves[0]]
    serial = SerialLeaves(TASK.env, {}, config, domain=domain)
    want = [serial.simulate([(x, 60)])[0] for x in asks]
    worker = LeafWorker(domain, config, "prog")
    got, stopped, count = [], 0, {}
    for k, leaf in enumerate(asks):
        count[leaf] = count.get(leaf, 0) + 1
        for n in (k + 1, 3 * k + 2):  # a message comes after n checks between queue entries
            calls = itertools.count(1)
            worker.think_ahead(lambda: next(calls) >= n)
            stopped += bool(worker.partial)
        got.append(worker.request(leaf, 60, count[leaf]))  # finishes a stopped simulation, or runs it
    assert stopped
    worker.note(leaves[1], 60, 4)  # another worker served simulations 3 and 4 of leaves[1]
    while worker.think_ahead(lambda: False):
        pass
    assert worker.done == {leaves[0]: 5, leaves[1]: 5}  # one past the tree on each
    got.append(worker.request(leaves[1], 60, 5))  # a copy, replayed
    want += [serial.simulate([(leaves[1], 60)])[0] for _ in range(3)][-1:]
    assert [(r.leaf, r.quality, r.status, r.program, r.stats.candidates) for r in got] == [
        (r.leaf, r.quality, r.status, r.program, r.stats.candidates) for r in want]


def test_pool_workers_use_the_env_args_the_domain_was_made_with():
    task = Task(env="karel-fourcorners", name="fc", eval_seeds=5, time_budget_s=60)
    domain = make(task.env, size=8)  # e.g. from --env-arg size=8
    a = driver.synthesize(task, domain, None, seed=0, method="pbr", workers=1).record
    b = driver.synthesize(task, domain, None, seed=0, method="pbr", workers=2).record
    assert a["program"] == b["program"] and a["candidates"] == b["candidates"]


def test_progressive_widening_bounds_the_children_by_the_visits():
    import dataclasses

    domain, config, sk = setup()
    for widening, expected in ((0.0, 7), (0.5, 3)):  # 3 predicates: 1 + 2*3 productions at the root
        cfg = dataclasses.replace(sk, widening=widening, sim_candidates=5, batch=1)
        search = PBRSket(SerialLeaves(TASK.env, {}, config, domain=domain), cfg)
        for _ in range(7):
            assert not search.round()
        # visits 1..7: ceil(sqrt(N)) allows a 2nd child at N = 2 and a 3rd at N = 5
        assert search.root.visits == 7 and len(search.root.children) == expected


def test_stall_discount_lowers_the_q_of_a_leaf_that_stops_improving():
    """With ``stall = 0.5`` a simulation that leaves its leaf's q where it was backs up
    q * 0.5**k, k the simulations in a row without a rise; a rise resets k."""
    import dataclasses

    from pbrlang.synth.complete import SearchStats
    from pbrlang.synth.leaves import LeafReport
    from pbrlang.synth.program import Program

    _, _, sk = setup()
    search = PBRSket(None, dataclasses.replace(sk, stall=0.5))
    leaf = nearest_leaf(expand(ROOT, None))
    backed = []
    for q in (0.4, 0.8, 0.8, 0.8, 0.9, 0.9):
        report = LeafReport(leaf, q, "budget", Program((), 0), (), SearchStats())
        search._record(report)
        backed.append(search._discounted(report))
    assert backed == [0.4, 0.8, 0.4, 0.2, 0.9, 0.45]
    plain = PBRSket(None, sk)  # stall = 1: off, as in the paper
    report = LeafReport(leaf, 0.8, "budget", Program((), 0), (), SearchStats())
    for _ in range(3):
        plain._record(report)
    assert plain._discounted(report) == 0.8
