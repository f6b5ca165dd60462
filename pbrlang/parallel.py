"""Local process pools behind the evaluator, leaf-search and restart-attempt interfaces.

:class:`PoolEvaluator` evaluates a program over seeds in chunks on worker
processes; :class:`PoolLeaves` keeps leaf sketches' searches alive in workers,
so MCTS can resume them there; :class:`PoolAttempts` runs restart attempts side
by side.  Workers rebuild the domain from its id and
env args, so nothing but plain data crosses process boundaries, and a cluster
backend can implement the same interfaces.  Results are per seed, per
leaf and per attempt exactly what the serial classes give.
"""

from __future__ import annotations

import atexit
import multiprocessing as mp
import os
import signal
import sys
import time
import weakref
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures import wait as wait_futures
from typing import Callable, Iterable

from pbrlang.domains.base import Domain, DomainSpec, adopt, fork_unsafe_domains, make, spec
from pbrlang.lang import ast as A
from pbrlang.runtime.evaluate import Evaluation, SerialEvaluator
from pbrlang.runtime.outcome import Budget

START_METHOD_VAR = "PBRLANG_START_METHOD"


def start_method() -> str:
    """How new worker processes start: ``$PBRLANG_START_METHOD`` if set; else fork where
    there is one and this process holds no state a fork may not copy (every domain made
    here is :attr:`~pbrlang.domains.base.Domain.fork_safe`, torch not imported): a
    forked worker is ready in milliseconds (benchmarks/pool_start.py).  Else forkserver
    (spawn where there is none): workers start from a clean process and rebuild the
    domain from its registry entry and env args."""
    available = mp.get_all_start_methods()
    chosen = os.environ.get(START_METHOD_VAR)
    if chosen:
        if chosen not in available:
            raise ValueError(f"{START_METHOD_VAR}={chosen!r}: this platform has {', '.join(available)}")
        return chosen
    if "fork" in available and os.name == "posix" and not fork_unsafe_domains() and "torch" not in sys.modules:
        return "fork"
    return "forkserver" if "forkserver" in available else "spawn"


def _context(s: DomainSpec):
    """The multiprocessing context for workers of domain ``s``.  A forkserver imports
    pbrlang's search and the domain's module once, so its workers fork ready to run."""
    ctx = mp.get_context(start_method())
    if ctx.get_start_method() == "forkserver":
        module = s.entry_point.partition(":")[0]
        ctx.set_forkserver_preload(["pbrlang.synth.driver"] + ([module] if "__main__" not in module else []))
    return ctx


def _rebuild(s: DomainSpec, env_args: dict) -> Domain:
    """A worker's domain: the parent's registry entry (a domain the parent registered at
    run time is then known in a spawned worker too) made with the parent's env args."""
    adopt(s)
    return make(s.id, **env_args)


def _worker_signals(main: int | None = None) -> None:
    """A worker passes SIGINT and SIGTERM on to the main process, which stops the run,
    writes its results and ends the workers; the worker itself does not die of them (a
    reply the main process waits for is never lost); the main process then stops its
    work through the pool's ``stop`` event (a handler must not take that event's lock:
    the worker may hold it when the signal arrives).  So a signal to the whole process group (Ctrl-C,
    ``timeout``, systemd, a scheduler) or to any one worker ends the run the same way.
    The pools end their workers with SIGKILL.  ``main`` is the main process (under
    forkserver a worker's parent is the fork server), default the parent."""
    parent = os.getppid()
    main = parent if main is None else main

    def forward(signum, frame):
        if os.getppid() == parent:  # not a process that adopted an orphan
            os.kill(main, signum)

    signal.signal(signal.SIGINT, forward)
    signal.signal(signal.SIGTERM, forward)


def _run_worker(target, inherited: list, *args) -> None:
    """A worker's entry: under fork it inherits the main process's ends of its own and
    earlier workers' pipes, which it closes, so it sees EOF when the main process dies."""
    for conn in inherited:
        conn.close()
    target(*args)


def _start_worker(ctx, target, args: tuple, conns: list, procs: list) -> None:
    """Start a worker process on a new pipe; its end joins ``conns``, the process ``procs``."""
    parent, child = ctx.Pipe()
    inherited = [parent, *conns] if ctx.get_start_method() == "fork" else []
    p = ctx.Process(target=_run_worker, args=(target, inherited, child, *args), daemon=True)
    p.start()
    child.close()
    conns.append(parent)
    procs.append(p)
    _WORKERS.add(p)


_WORKERS: "weakref.WeakSet" = weakref.WeakSet()
"""Worker processes started here and not yet collected."""


@atexit.register
def _kill_workers() -> None:
    """End workers still running at exit, before multiprocessing's own exit hook (registered
    earlier, so run later) would wait for them: a worker passes SIGTERM on instead of dying."""
    for p in list(_WORKERS):
        if p.is_alive():
            p.kill()


class WorkerLost(RuntimeError):
    """A worker process died (killed, or out of memory) while the run needed it."""


def default_workers() -> int:
    """The machine's cores (what ``--workers`` defaults to)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


# ----- evaluation over seeds ------------------------------------------------------------

_DOMAINS: dict = {}


def _evaluate_chunk(s: DomainSpec, env_args: dict, program: A.Program, seeds: list[int], budget: Budget) -> Evaluation:
    key = (s.id, tuple(sorted(env_args.items())))
    domain = _DOMAINS.get(key)
    if domain is None:
        domain = _DOMAINS[key] = _rebuild(s, env_args)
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
        s = spec(domain.id)
        pool = ProcessPoolExecutor(self.workers, mp_context=_context(s), initializer=_worker_signals,
                                   initargs=(os.getpid(),))
        try:
            futures = [pool.submit(_evaluate_chunk, s, domain.env_args, program, c, budget) for c in chunks]
            for f, c in zip(futures, chunks):
                while progress is not None and not f.done():
                    wait_futures([f], timeout=0.1)
                    progress(0)  # may raise to abandon the evaluation, as below
                ev.episodes.extend(f.result().episodes)
                if progress is not None:
                    progress(len(c))
        except BaseException:
            processes = list((pool._processes or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for p in processes:
                p.kill()
            raise
        pool.shutdown()
        return ev


def evaluator(workers: int):
    return SerialEvaluator() if workers <= 1 else PoolEvaluator(workers)


# ----- leaf searches --------------------------------------------------------------------


def _leaf_worker(conn, stop, main: int, s: DomainSpec, env_args: dict, config, low: str) -> None:
    from pbrlang.synth.leaves import LeafWorker

    _worker_signals(main)
    parent = os.getppid()
    # a search also ends if the main process has died (this worker was then adopted): an
    # orphan must not go on searching until its request is done
    cut = lambda: stop.is_set() or os.getppid() != parent  # noqa: E731
    leaves = LeafWorker(_rebuild(s, env_args), config, low, cut)
    waiting = lambda: conn.poll() or cut()  # noqa: E731
    try:
        while True:
            while not waiting() and leaves.think_ahead(waiting):
                pass  # waiting: run leaves ahead, or copy other workers' leaves
            msg = conn.recv()
            if msg is None:
                break
            kind, leaf, candidates, k = msg
            if kind == "note":
                leaves.note(leaf, candidates, k)
            else:
                conn.send((leaves.request(leaf, candidates, k), leaves.progress()))
    except (EOFError, OSError):
        pass  # the main process has gone
    os._exit(0)  # not freeing the searches' objects one by one: that can take seconds


class PoolLeaves:
    """Leaf searches spread over worker processes (:class:`~pbrlang.synth.leaves.LeafWorker`).

    Every worker hears of every simulation asked for, and copies the most-asked leaves
    while it waits; a request goes to the worker with the fewest simulations left to
    run for it (this round's other requests counted), so the hot leaves of PBR_Sket's
    tree end up shared by all workers instead of queued on one.
    """

    def __init__(self, env: str, env_args: dict, config, low: str, workers: int):
        self.args = (spec(env), env_args, config, low)
        self.workers = max(1, workers)
        self.conns: list = []
        self.procs: list = []
        self.asked: dict[tuple, int] = {}
        self.progress: list[dict[tuple, int]] = []
        """Simulations each worker has finished per leaf, as of its last reply."""
        self.stop = None
        """Set when the run is cut short: the workers then answer at once."""

    def _start(self) -> None:
        ctx = _context(self.args[0])
        self.stop = ctx.Event()
        for _ in range(self.workers):
            _start_worker(ctx, _leaf_worker, (self.stop, os.getpid(), *self.args), self.conns, self.procs)
            self.progress.append({})

    def simulate(self, requests: list[tuple[tuple, int]], cut: Callable[[], bool] | None = None) -> list:
        from multiprocessing.connection import wait

        if not self.conns:
            self._start()
        # A round's requests are all sent before any reply is read, so different workers
        # run them at the same time.
        load = [0] * self.workers
        waiting: dict[int, list[int]] = {}  # per worker, the requests it has still to answer, in order
        for r, (leaf, n) in enumerate(requests):
            k = self.asked[leaf] = self.asked.get(leaf, 0) + 1
            w = min(range(self.workers), key=lambda i: (load[i] + max(0, k - self.progress[i].get(leaf, 0)), i))
            load[w] += max(1, k - self.progress[w].get(leaf, 0))
            for j, conn in enumerate(self.conns):
                try:
                    conn.send(("request" if j == w else "note", leaf, n, k))
                except OSError:
                    raise WorkerLost(f"leaf-search worker {j} died") from None
            waiting.setdefault(w, []).append(r)
        reports: list = [None] * len(requests)
        while waiting:
            if cut is not None and not self.stop.is_set() and cut():
                self.stop.set()
            for conn in wait([self.conns[w] for w in waiting], 0.05):
                w = self.conns.index(conn)
                try:
                    report, self.progress[w] = conn.recv()
                except (EOFError, OSError):
                    raise WorkerLost(f"leaf-search worker {w} died") from None
                reports[waiting[w].pop(0)] = report
                if not waiting[w]:
                    del waiting[w]
        return reports

    def close(self) -> None:
        if self.stop is not None:
            self.stop.set()  # work still running (ahead, or for a worker that died) ends now
        for c in self.conns:
            try:
                c.send(None)
                c.close()
            except (OSError, BrokenPipeError):
                pass
        for p in self.procs:
            p.join(timeout=2)
            if p.is_alive():
                p.kill()
        self.conns, self.procs = [], []


# ----- restart attempts -----------------------------------------------------------------


def _attempt_worker(conn, main: int, s: DomainSpec, env_args: dict, sketch, method: str) -> None:
    from pbrlang.synth.driver import Search

    _worker_signals(main)
    domain = _rebuild(s, env_args)  # kept from one attempt to the next, with its cache of starts
    try:
        while True:
            msg = conn.recv()
            if msg is None:
                break
            if msg[0] != "run":
                continue  # the stop of an attempt that had already ended
            _, k, task, run_seed = msg
            last = [0.0]

            def progress(search, k=k, last=last) -> None:
                now = time.perf_counter()
                if now - last[0] >= 0.25:
                    last[0] = now
                    conn.send(("progress", k, search.stats.candidates, search.best_reward))

            # a stop message, or the main process's end of the pipe closing, ends the search
            result, extra = Search(task, domain, sketch, run_seed, method, 1).run(progress, conn.poll)
            conn.send(("done", k, result, extra))
    except (EOFError, OSError):
        pass  # the main process has gone
    os._exit(0)  # not freeing the searches' objects one by one: that can take seconds


class PoolAttempts:
    """Restart attempts side by side, one per worker process at a time, each attempt's
    search serial (:func:`~pbrlang.synth.driver.run_attempts`).  A worker keeps its
    domain, and so its cache of initial states, from one attempt to the next.  An attempt
    is stopped by a message (its search then ends ``interrupted``)."""

    def __init__(self, env: str, env_args: dict, sketch, method: str, workers: int):
        self.conns: list = []
        self.procs: list = []
        self.running: dict[int, int] = {}
        """Attempt -> the worker running it."""
        s = spec(env)
        ctx = _context(s)
        for _ in range(max(1, workers)):
            _start_worker(ctx, _attempt_worker, (os.getpid(), s, env_args, sketch, method), self.conns, self.procs)

    def idle(self) -> int:
        """How many workers have no attempt."""
        return len(self.conns) - len(self.running)

    def start(self, k: int, task, run_seed: int) -> None:
        w = min(set(range(len(self.conns))) - set(self.running.values()))
        self.running[k] = w
        self.conns[w].send(("run", k, task, run_seed))

    def stop(self, k: int) -> None:
        self.conns[self.running[k]].send(("stop",))

    def receive(self, timeout: float) -> list[tuple]:
        """The messages that arrive within ``timeout``: ``("progress", k, candidates,
        best)`` and ``("done", k, result, extra)`` (after which the worker is idle)."""
        from multiprocessing.connection import wait

        msgs = []
        for conn in wait(self.conns, timeout):
            try:
                msg = conn.recv()
            except (EOFError, OSError):
                raise WorkerLost("a restart attempt's worker process died") from None
            if msg[0] == "done":
                del self.running[msg[1]]
            msgs.append(msg)
        return msgs

    def close(self) -> None:
        """End the workers; attempts still running are discarded."""
        busy = set(self.running.values())
        for w, (c, p) in enumerate(zip(self.conns, self.procs)):
            if w in busy:
                p.kill()
            else:
                try:
                    c.send(None)
                except (OSError, BrokenPipeError):
                    pass
            c.close()
        for p in self.procs:
            p.join(timeout=2)
            if p.is_alive():
                p.kill()
        self.conns, self.procs, self.running = [], [], {}
