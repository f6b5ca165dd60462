"""Repairing a lifted procedure where a later curriculum step uses it (§4.3).

A procedure lifted from one step (``findobject(o1)``, learned on goals in open rooms)
may not return when a later step calls it on other objects in other worlds
(``findobject(key)`` in DoorKey's narrow key room): the step's search then blames the
composition, which may be right, for the procedure, which is not.  Here the call
site's own runs say what the call is for and where it fails:

- :func:`call_sites` runs the step's best program and records, for each library call
  its main body makes, the worlds at entry and whether the call returned;
- :func:`postcondition` infers what the call must achieve: the literals over its
  objects (``present(key)``, ``not leftIs(key)``) that hold at every return in the runs
  that solved the step (nothing written by hand: the program that composes the call
  says it, as §4.1 infers annotations from runs);
- :class:`RepairWorlds` re-opens the procedure's synthesis on its own task's worlds
  (its own reward, its objects bound to the call's) together with the call site's
  entry worlds, rewarded for ending where the postcondition holds (a held reward:
  the procedure has to return there).

The repaired procedure is a new library entry (the curriculum writes it next to the
old one, which stays), offered wherever the old one is; it is kept only if it still
solves the procedure's own task.
"""

from __future__ import annotations

import dataclasses
import re
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from pbrlang.domains.base import Domain, World, make
from pbrlang.lang import ast as A
from pbrlang.lang.parser import parse
from pbrlang.runtime.evaluate import SerialEvaluator
from pbrlang.runtime.interpreter import Interpreter, _Stop
from pbrlang.runtime.outcome import Budget, Status
from pbrlang.synth import driver
from pbrlang.synth.lift import Lifted, lift
from pbrlang.synth.task import Task, episode_budget

Literal = tuple[str, tuple[str, ...], bool]
"""``(predicate, objects, value)``: ``("present", ("key",), True)`` is ``present(key)``."""


@dataclass
class Site:
    """One library call of a program's main body (``findobject(key)``), over a set of runs."""

    name: str
    args: tuple[str, ...]
    entries: dict[int, World] = field(default_factory=dict)
    """Seed -> the world at the call's first entry in that run (a copy)."""
    stuck: set[int] = field(default_factory=set)
    """Seeds whose run a budget stopped inside the call (it never returned)."""
    returns: dict[int, list[dict[tuple[str, tuple[str, ...]], bool]]] = field(default_factory=dict)
    """Seed -> the call's literals at each of its returns in that run."""

    def text(self) -> str:
        return f"{self.name}({', '.join(self.args)})"


def site_literals(domain: Domain, args: tuple[str, ...]) -> list[tuple[str, tuple[str, ...]]]:
    """The ground predicates about the call's objects only (``present(key)``), the
    vocabulary of a postcondition: what the call did to them, not where it left the
    agent in general."""
    return [(n, a) for n, a in domain.signature.ground_predicates() if a and set(a) <= set(args)]


class _Tracer(Interpreter):
    """The reference interpreter, recording the main body's library calls into ``sites``."""

    def __init__(self, program: A.Program, domain: Domain, budget: Budget, library: set[str],
                 sites: dict[tuple, Site], stop_at: tuple | None = None):
        super().__init__(program, domain, budget)
        self.library, self.sites, self.stop_at, self.seed = library, sites, stop_at, 0
        self.entered: World | None = None

    def call(self, s: A.Call, proc: A.ProcDef, env: dict[str, str], depth: int) -> None:
        if depth or proc.name not in self.library:
            return super().call(s, proc, env, depth)
        key = (proc.name, tuple(env.get(a, a) for a in s.args))
        if key == self.stop_at:
            self.entered = self.world.copy()
            raise _Stop(Status.FINISHED, s)
        site = self.sites.setdefault(key, Site(*key))
        site.entries.setdefault(self.seed, self.world.copy())
        try:
            super().call(s, proc, env, depth)
        except _Stop as stop:
            if stop.status.is_budget:
                site.stuck.add(self.seed)
            raise
        site.returns.setdefault(self.seed, []).append(
            {(n, a): bool(self._pred(n)(self.world, *a)) for n, a in site_literals(self.domain, key[1])})


def call_sites(program: A.Program, domain: Domain, seeds, budget: Budget, library: set[str]) -> tuple[
        dict[tuple, Site], set[int]]:
    """The main body's calls of ``library`` procedures over runs from ``seeds`` (``program``
    linked: its procedures included), and the seeds whose run succeeded."""
    sites: dict[tuple, Site] = {}
    tracer = _Tracer(program, domain, budget, library, sites)
    solved = set()
    for seed in seeds:
        tracer.seed = seed
        out = tracer.run(domain.reset(seed))
        if domain.is_success(out.world, out.reward):
            solved.add(seed)
    return sites, solved


def postcondition(site: Site, solved: set[int]) -> tuple[Literal, ...] | None:
    """The literals that hold at every return of ``site`` in the runs that succeeded;
    None when no such run returned from it, or they agree on none (nothing to learn
    what it is for: a call without objects, ``crossing()``, has no literals at all)."""
    states = [lits for seed in sorted(solved) for lits in site.returns.get(seed, ())]
    if not states:
        return None
    first = states[0]
    return tuple((n, a, v) for (n, a), v in first.items() if all(s[(n, a)] == v for s in states)) or None


def holds(post: tuple[Literal, ...], world: World, pred: Callable[[str], Callable]) -> bool:
    return all(bool(pred(n)(world, *a)) == v for n, a, v in post)


class Bound:
    """A world of :class:`RepairWorlds`: a world of either domain, the objects the
    program names bound to the world's own (``bind``), and for a call site's world its
    postcondition (``post``: rewarded while it holds, as a held subgoal is)."""

    __slots__ = ("world", "bind", "post", "met")

    def __init__(self, world: World, bind: dict[str, str], post: tuple[Literal, ...] | None, met: bool = False):
        self.world, self.bind, self.post, self.met = world, bind, post, met
        """``met``: whether ``post`` held after the last step (False before the first)."""

    def __getattr__(self, name: str) -> Any:
        return getattr(self.world, name)

    def copy(self) -> "Bound":
        return Bound(self.world.copy(), self.bind, self.post, self.met)


class RepairWorlds(Domain):
    """The procedure's own task and a call site's entry worlds as one domain.

    Even seeds are the procedure's own task (``origin``, its worlds and reward, the
    objects of the call site bound to those of the procedure's own call); odd seeds are
    the call site's: the caller's world for that seed, run by ``caller`` up to the
    first entry into ``site`` (a seed whose run never gets there takes the next one
    that does), rewarded by ``post`` held at the end.  Programs are written in the call
    site's objects (``present(key)``), as the step that calls them does.
    """

    ENTRY_TRIES = 20
    """Seeds tried, ``seed + k * 10**7``, for a run that reaches the call where its
    postcondition does not hold yet (a world it already holds in teaches nothing: the
    reward, as a held subgoal's, comes with a step)."""

    def __init__(self, origin: Domain, bind: dict[str, str], caller: Domain, program: A.Program,
                 site: tuple[str, tuple[str, ...]], post: tuple[Literal, ...], library: set[str]):
        self.origin, self.origin_bind, self.caller, self.post = origin, bind, caller, post
        self.signature = caller.signature
        self.horizon = max(origin.horizon, caller.horizon)
        self._program, self._site, self._library = program, site, library
        self._entries: dict[int, World] = {}

    def entry(self, seed: int) -> World | None:
        """The caller's world of ``seed`` where its program first enters the call, or None."""
        tracer = _Tracer(self._program, self.caller, Budget(), self._library, {}, stop_at=self._site)
        tracer.run(self.caller.reset(seed))
        return tracer.entered

    def reset(self, seed: int) -> Bound:
        if seed % 2 == 0:
            return Bound(self.origin.reset(seed), self.origin_bind, None)
        start = self._entries.get(seed)
        if start is None:
            start = self._entries[seed] = self._entry_world(seed)
        return Bound(start.copy(), {}, self.post)

    def _entry_world(self, seed: int) -> World:
        for k in range(self.ENTRY_TRIES):
            world = self.entry(seed + k * 10**7)
            if world is not None and not holds(self.post, world, self.caller.predicate):
                return world
        return self.caller.reset(seed)

    def _domain(self, w: Bound) -> Domain:
        return self.caller if w.post is not None else self.origin

    def predicate(self, name: str) -> Callable[..., bool]:
        own, other = self.origin.predicate(name), self.caller.predicate(name)

        def pred(w: Bound, *objs: str) -> bool:
            f = own if w.post is None else other
            return f(w.world, *[w.bind.get(o, o) for o in objs])

        return pred

    def skill(self, name: str) -> Callable[..., float]:
        own, other = self.origin.skill(name), self.caller.skill(name)
        caller_pred = self.caller.predicate

        def act(w: Bound, *objs: str) -> float:
            if w.post is None:
                return own(w.world, *[w.bind.get(o, o) for o in objs])
            other(w.world, *objs)
            met = holds(w.post, w.world, caller_pred)
            if met == w.met:
                return 0.0
            w.met = met
            return 1.0 if met else -1.0

        return act

    def abstraction(self) -> Callable[[Bound], int]:
        """The worlds' own domains' alpha, each bit of a bound world's taken from the
        predicate on the object it is bound to (``present(key)``'s from ``present(goal)``)."""
        ground = self.signature.ground_predicates()
        if any(d.signature.ground_predicates() != ground for d in (self.origin, self.caller)):
            return super().abstraction()  # the bits are laid out otherwise: probe each predicate
        index = {g: i for i, g in enumerate(ground)}
        moved = [(index[(n, tuple(self.origin_bind.get(o, o) for o in a))], i) for i, (n, a) in enumerate(ground)]
        own, other = self.origin.abstraction(), self.caller.abstraction()

        def alpha(w: Bound) -> int:
            if w.post is not None:
                return other(w.world)
            bits, out = own(w.world), 0
            for src, dst in moved:
                if bits >> src & 1:
                    out |= 1 << dst
            return out

        return alpha

    def cycle_keys(self):
        keys = {id(d): d.cycle_keys() for d in (self.origin, self.caller)}
        if any(k is None for k in keys.values()):
            return None

        def probe(w: Bound):
            return keys[id(self._domain(w))][0](w.world)

        def state(w: Bound):
            return keys[id(self._domain(w))][1](w.world), w.met

        return probe, state

    def is_success(self, world: Bound, total_reward: float) -> bool:
        if world.post is None:
            return self.origin.is_success(world.world, total_reward)
        return world.met


REPAIR_OF = re.compile(r"^// repair of: (\w+)$", re.M)
"""The header line of a repaired procedure's library file, naming the procedure it repairs."""


def repairs(library) -> dict[str, str]:
    """Repaired procedure -> the procedure it repairs, from the library files' headers."""
    out = {}
    for name, stem in library.files.items():
        m = REPAIR_OF.search((library.directory / f"{stem}.pbr").read_text(encoding="utf-8"))
        if m is not None:
            out[name] = m.group(1)
    return out


@dataclass(frozen=True)
class Origin:
    """Where a library procedure came from: the curriculum step's task, and the call
    that solves it (its library file's ``// call:`` header)."""

    task: Task
    args: tuple[str, ...]


def repair_calls(step: Task, domain: Domain, program_text: str, origins: dict[str, Origin], seed: int,
                 verify_seeds: int, suffix: str, log: Callable[[str], None]) -> list[tuple[Lifted, Origin, str]]:
    """For each library call of the step's best program that a budget stopped on some
    of the step's training or validation worlds (the most stuck call of each procedure),
    a repaired procedure: searched on its origin's worlds and the call site's
    (:class:`RepairWorlds`), lifted as ``<procedure>_<suffix>``, and checked on its
    origin's task.  The repairs together take at most the step's own search budget,
    each an equal share of what is left.  Returns ``(procedure, origin, why)`` for each
    one kept."""
    library = domain.library
    program = library.link(parse(program_text))
    budget = episode_budget(step)
    seeds = driver.train_seeds(step, seed) + driver.validation_seeds(step, seed)
    sites, solved = call_sites(program, domain, seeds, budget, set(library.procedures))
    todo = []
    for key, site in sorted(sites.items(), key=lambda kv: -len(kv[1].stuck)):  # the most stuck call of each procedure
        if not site.stuck or any(site.name == s.name for _, s, _, _ in todo):
            continue
        post, origin = postcondition(site, solved), origins.get(site.name)
        if post is None or origin is None:
            log(f"repair {site.text()}: skipped, " + ("no postcondition: no solved run returns from it, or "
                                                       "its returns agree on no literal about its objects"
                                                       if post is None else "not lifted from a curriculum step"))
        else:
            todo.append((key, site, post, origin))
    kept = []
    start = time.perf_counter()
    for i, (key, site, post, origin) in enumerate(todo):
        head = f"repair {site.text()} (stuck on {len(site.stuck)} of {len(site.entries)} worlds that call it)"
        post_text = " and ".join(("" if v else "not ") + f"{n}({', '.join(a)})" for n, a, v in post)
        bind = dict(zip(site.args, origin.args))
        left = step.time_budget_s - (time.perf_counter() - start)
        task = _repair_task(origin.task, site.args, origin.args)
        share = max(0.0, left) / (len(todo) - i)  # an equal share of what is left: one hard repair does not starve the rest
        task = dataclasses.replace(task, time_budget_s=min(task.time_budget_s, share))
        rdomain = RepairWorlds(make(origin.task.env, **origin.task.env_args), bind, domain, program, key, post,
                               set(library.procedures))
        # serial: workers would rebuild the domain from a registry id, and this one has none
        s = driver.synthesize(task, rdomain, None, seed, eval_progress=_skip_eval, workers=1)
        r = s.record
        if r["status"] != "solved":
            log(f"{head} to end at {post_text}: {r['status']} in {r['search_time_s']:.1f} s; not added")
            continue
        name = f"{site.name}_{suffix}"
        lifted = lift(parse(s.program_text), name, domain.signature)
        call = A.Call(name, tuple(bind.get(o, o) for o in lifted.objects))
        reward = _verify(lifted.procedure, call, origin.task, verify_seeds)
        ok = reward >= origin.task.threshold - 1e-9
        log(f"{head} to end at {post_text}: solved in {r['search_time_s']:.1f} s; on its own task "
            f"{call.name}({', '.join(call.args)}) reaches {reward:.3f} over {verify_seeds} seeds"
            + ("" if ok else "; not added"))
        if ok:
            kept.append((lifted, origin, f"ends at {post_text} where {step.name} calls {site.text()}; "
                         f"searched {r['search_time_s']:.1f} s; its own task: {reward:.3f} over {verify_seeds} seeds"))
    return kept


def _repair_task(origin: Task, site_args: tuple[str, ...], origin_args: tuple[str, ...]) -> Task:
    """The origin step's task, its DSL in the call site's objects (``present(goal)``
    becomes ``present(key)``), with twice the training and validation worlds (half
    its own, half the call site's), and no library of its own."""
    rename = dict(zip(origin_args, site_args))

    def spec(text: str) -> str:
        return re.sub(r"\(([^)]*)\)", lambda m: "(" + ", ".join(rename.get(a.strip(), a.strip())
                                                                 for a in m.group(1).split(",")) + ")", text)

    return dataclasses.replace(
        origin, name=f"{origin.name}-repair", library=None, procedures=(),
        actions=None if origin.actions is None else tuple(spec(a) for a in origin.actions),
        predicates=None if origin.predicates is None else tuple(spec(p) for p in origin.predicates),
        train_seeds=2 * origin.train_seeds, validation_seeds=2 * origin.validation_seeds,
        validation_env_args={}, validation_envs=())


def _verify(procedure: A.ProcDef, call: A.Call, origin: Task, seeds: int) -> float:
    domain = make(origin.env, **origin.env_args)
    program = A.Program(body=(call,), procedures=(procedure,))
    return SerialEvaluator().evaluate(program, domain, driver.verify_seeds(seeds), episode_budget(origin)).mean_reward


def _skip_eval(n: int) -> None:
    raise driver.EvaluationSkipped()
