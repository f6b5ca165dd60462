"""Local process pools behind the evaluator and leaf-search interfaces.

:class:`PoolEvaluator` evaluates a program over seeds in chunks on worker
processes; :class:`PoolLeaves` keeps each leaf sketch's search alive in one
worker, so MCTS can resume it there.  Workers rebuild the domain from its id and
env args, so nothing but plain data crosses process boundaries, and a cluster
backend can implement the same two interfaces.  Results are per seed and per
leaf exactly what the serial classes give.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
from concurrent.futures import ProcessPoolExecutor
from typing import Callable, Iterable

from pbrlang.domains.base import Domain, make
from pbrlang.lang import ast as A
from pbrlang.runtime.evaluate import Evaluation, SerialEvaluator
from pbrlang.runtime.outcome import Budget

_CTX = mp.get_context("fork" if "fork" in mp.get_all_start_methods() and os.name == "posix" else "spawn")
"""fork where there is one (a worker is ready in milliseconds; workers only compute and
reply on their pipe), spawn elsewhere."""


def _ignore_interrupts() -> None:
    """Workers leave Ctrl-C to the main process, which stops them and writes its results."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def default_workers() -> int:
    """The machine's cores (what ``--workers`` defaults to)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


# ----- evaluation over seeds ------------------------------------------------------------

_DOMAINS: dict = {}


def _evaluate_chunk(env: str, env_args: dict, program: A.Program, seeds: list[int], budget: Budget) -> Evaluation:
    key = (env, tuple(sorted(env_args.items())))
    domain = _DOMAINS.get(key)
    if domain is None:
        domain = _DOMAINS[key] = make(env, **env_args)
    return SerialEvaluator().evaluate(program, domain, seeds, budget)


class PoolEvaluator:
    """Evaluation on ``workers`` processes; below ``min_seeds`` seeds it stays in-process."""

    def __init__(self, workers: int, min_seeds: int = 200):
        self.workers = max(1, workers)
        self.min_seeds = min_seeds

    def evaluate(
        self,
        program: A.Program,
        domain: Domain,
        seeds: Iterable[int],
        budget: Budget = Budget(),
        progress: Callable[[int], None] | None = None,
    ) -> Evaluation:
        seeds = list(seeds)
        if self.workers == 1 or len(seeds) < self.min_seeds or not domain.id:
            return SerialEvaluator().evaluate(program, domain, seeds, budget, progress)
        size = max(1, len(seeds) // (self.workers * 4))
        chunks = [seeds[i : i + size] for i in range(0, len(seeds), size)]
        ev = Evaluation()
        with ProcessPoolExecutor(self.workers, mp_context=_CTX, initializer=_ignore_interrupts) as pool:
            futures = [pool.submit(_evaluate_chunk, domain.id, domain.env_args, program, c, budget) for c in chunks]
            for f, c in zip(futures, chunks):
                ev.episodes.extend(f.result().episodes)
                if progress is not None:
                    progress(len(c))
        return ev


def evaluator(workers: int):
    return SerialEvaluator() if workers <= 1 else PoolEvaluator(workers)


# ----- leaf searches --------------------------------------------------------------------


def _leaf_worker(conn, env: str, env_args: dict, config, low: str) -> None:
    from pbrlang.synth.leaves import simulate_leaf

    _ignore_interrupts()
    domain = make(env, **env_args)
    searches: dict = {}
    while True:
        msg = conn.recv()
        if msg is None:
            break
        leaf, candidates = msg
        conn.send(simulate_leaf(searches, domain, config, low, leaf, candidates))
    conn.close()


class PoolLeaves:
    """Leaf searches spread over worker processes; a leaf always goes to the same worker."""

    def __init__(self, env: str, env_args: dict, config, low: str, workers: int):
        self.args = (env, env_args, config, low)
        self.workers = max(1, workers)
        self.conns: list = []
        self.procs: list = []
        self.home: dict[tuple, int] = {}
        self.load: list[int] = []

    def _start(self) -> None:
        for _ in range(self.workers):
            parent, child = _CTX.Pipe()
            p = _CTX.Process(target=_leaf_worker, args=(child, *self.args), daemon=True)
            p.start()
            child.close()
            self.conns.append(parent)
            self.procs.append(p)
            self.load.append(0)

    def simulate(self, requests: list[tuple[tuple, int]]) -> list:
        if not self.conns:
            self._start()
        # New leaves go to the least-loaded worker; a round's leaves are sent before any reply
        # is read, so different workers run them at the same time.
        sent: list[int] = []
        for leaf, n in requests:
            w = self.home.get(leaf)
            if w is None:
                w = self.home[leaf] = min(range(self.workers), key=lambda i: (self.load[i], i))
                self.load[w] += 1
            self.conns[w].send((leaf, n))
            sent.append(w)
        return [self.conns[w].recv() for w in sent]

    def close(self) -> None:
        for c in self.conns:
            try:
                c.send(None)
                c.close()
            except (OSError, BrokenPipeError):
                pass
        for p in self.procs:
            p.join(timeout=2)
            if p.is_alive():
                p.terminate()
        self.conns, self.procs = [], []
