"""The synthesis rules of Figs. 9, 13, 16 and 17, and REDUCE, which applies them
while executing a (partial) program from a state: ``sigma, S |> S', sigma', r``.

Each rule that rewrites a statement is a function named after it.  The rules
that only steer execution (IF-T, IF-F, WHILE-SKIP, WHILE-SKETCH1, WHILE-SKETCH2,
COMP1, COMP2) are the branches of :class:`Reducer`, marked where they occur.

Theorem 4.1 (soundness) — if ``sigma, S |> S', sigma', r`` then
``<sigma, S'> => sigma', r`` — is property-tested against :func:`run_plain`.
"""

from __future__ import annotations

import time
from typing import Callable

from pbrlang.domains.base import can_copy
from pbrlang.runtime.abstraction import Conjunction
from pbrlang.runtime.outcome import Budget, Status
from pbrlang.synth.program import Act, Hole, If, Lit, Program, Skip, While

# Signals a statement's execution ends with.
OK, STOP, END, PRUNE, SKIP = range(5)


# ----- action rules (Fig. 9) ---------------------------------------------------------


def action_hoare(c: Act, before: Conjunction, after: Conjunction) -> Act:
    """ACTION-HOARE: a newly enumerated action gets {alpha(sigma)} c {alpha(sigma')}."""
    return Act(c.name, c.args, before, after)


def action_monitor(c: Act, after: int) -> bool:
    """ACTION-MONITOR applies (nothing changes) when alpha(sigma') => psi."""
    return c.post is not None and c.post.holds(after)


def action_widen(c: Act, after: Conjunction) -> Act:
    """ACTION-WIDEN: psi := psi |_| alpha(sigma') for an unseen post-state."""
    return Act(c.name, c.args, c.pre, after if c.post is None else c.post.join(after))


def lazybranch_options(pre: Conjunction, bits: int) -> tuple[Lit, ...]:
    """The conditions b with b(sigma) true where phi disagrees with sigma."""
    diff = (bits ^ pre.value) & pre.care
    out = []
    i = 0
    while diff:
        if diff & 1:
            out.append((i, bool(bits >> i & 1)))
        diff >>= 1
        i += 1
    return tuple(out)


def action_lazybranch(c: Act, bits: int, hole_id: int) -> If | None:
    """ACTION-LAZYBRANCH: when not phi(sigma), an ``if (b) { ??S }`` goes before c.

    Returns the new pending ``if`` (whose first hole is ``hole_id``; the other
    admissible conditions are kept as its options), or None if phi(sigma) holds.
    """
    if c.pre is None or c.pre.holds(bits):
        return None
    options = lazybranch_options(c.pre, bits)
    return If(options[0], (Hole(hole_id),), (), True, options)


# ----- compound rules -------------------------------------------------------------------


def compound_hoare_widen(pre: Conjunction | None, post: Conjunction | None, before: Conjunction, after: Conjunction):
    """COMPOUND-HOARE (first execution) / COMPOUND-WIDEN (later ones) for a compound statement."""
    if pre is not None and not pre.holds(before.value):
        pre = pre.join(before)
    if post is not None and not post.holds(after.value):
        post = post.join(after)
    return (before if pre is None else pre, after if post is None else post)


# ----- conditional rules (Fig. 13) ------------------------------------------------------


def join(cond: Lit, s1: tuple, s2: tuple) -> tuple | None:
    """The paper's join(S1, S2): find a merge point for ``if (b) {S1}; S2``.

    ``s1`` is ``s_1; ...; {phi_k} s_k {psi_k}; skip``.  The merge point is the first
    action ``s_j`` of ``s2`` equal to ``s_k`` with psi_k => psi_j.  Returns
    ``(if (b) S1' else S2', {phi_k |_| phi_j} s_j {psi_j}, S2'')`` or None.
    """
    if len(s1) < 2 or type(s1[-1]) is not Skip or type(s1[-2]) is not Act:
        return None
    sk = s1[-2]
    if sk.post is None:
        return None
    for j, sj in enumerate(s2):
        if sk.same_action(sj) and sj.post is not None and sk.post.implies(sj.post):
            merged = Act(sj.name, sj.args, sk.pre.join(sj.pre), sj.post)
            branch = If(cond, s1[:-2], s2[:j], False, (), None, merged.pre)
            return branch, merged, s2[j + 1 :]
    return None


def if_merge(cond: Lit, s1: tuple, s2: tuple) -> tuple | None:
    """IF-MERGE: the merged statements, or None for IF-MERGE-FAIL (the program is pruned)."""
    merged = join(cond, s1, s2)
    if merged is None:
        return None
    branch, act, rest = merged
    return (branch, act) + rest


def return_join(cond: Lit, s1: tuple, s2: tuple, state: Conjunction) -> tuple | None:
    """IF-MERGE onto ``return`` (an extension, for a solved hole): S1 ends where the
    task is done, so its branch rejoins S2 at S2's first top-level ``return``:
    ``if (b) {S1'} else {S2'}; {phi_j |_| alpha(sigma)} return; S2''``, or None."""
    if not s1 or type(s1[-1]) is not Skip:
        return None
    for j, sj in enumerate(s2):
        if type(sj) is Act and sj.name == "return":
            pre = state if sj.pre is None else sj.pre.join(state)
            ret = Act(sj.name, sj.args, pre, None)
            return (If(cond, s1[:-1], s2[:j], False, (), None, pre), ret) + s2[j + 1 :]
    return None


def if_erase_applies(pending: If, s2: tuple) -> bool:
    """IF-ERASE: the body's first (new) action is the first action of S2."""
    return (
        bool(pending.then)
        and type(pending.then[0]) is Act
        and pending.then[0].pre is None
        and bool(s2)
        and pending.then[0].same_action(s2[0])
        and s2[0].pre is not None
    )


def if_erase(c1: Act, c2: Act, before: Conjunction, after: Conjunction) -> Act:
    """IF-ERASE: drop the conditional; {phi2 |_| phi1} c {psi1 |_| psi2}."""
    if c2.name == "return":
        return Act(c2.name, c2.args, c2.pre.join(before), None)
    return Act(c2.name, c2.args, c2.pre.join(before), after if c2.post is None else c2.post.join(after))


# ----- loop rules (Fig. 16) --------------------------------------------------------------


def while_synth_prunes(cond_holds_after_body: bool) -> bool:
    """WHILE-SYNTH: a just-completed body must leave the loop condition true, else prune."""
    return not cond_holds_after_body


# ----- library procedures as actions (§4.3) -------------------------------------------------


class ProcedureSkill:
    """A library procedure offered as an action: its body, instantiated per object tuple.

    Where ``skills[name]`` is one of these, an action ``name(o...)`` runs the body
    with the plain semantics and the caller's counters and budget (its skill calls
    count toward the horizon, the call and its loops toward the fuel, nested calls
    toward the depth limit); ``return`` ends the procedure.
    REDUCE treats the call as one action: it gets ``{pre} c {post}`` like any other,
    and nothing inside the library is rewritten.
    """

    __slots__ = ("name", "bodies")

    def __init__(self, name: str, bodies: dict[tuple[str, ...], tuple]):
        self.name, self.bodies = name, bodies

    def __reduce__(self):
        return (ProcedureSkill, (self.name, self.bodies))


def call_procedure(run, proc: ProcedureSkill, args: tuple) -> Status | None:
    """Run a procedure body on ``run`` (a plain run); the status if it ended the episode.

    The call is checked as the interpreter checks one: depth, then fuel and seconds.
    """
    if run.depth >= run.limits.max_depth:
        return Status.DEPTH
    try:
        if run.iterations >= run.fcap:
            run.limits.spend(run)
        else:
            run.iterations += 1
        run.depth += 1
        try:
            run.seq(proc.bodies[args])
        finally:
            run.depth -= 1
    except _Halt as h:
        if h.status is not Status.RETURNED:
            return h.status
    return None


# ----- budgets ------------------------------------------------------------------------------


class Limits:
    """One run's budget (a resolved :class:`~pbrlang.runtime.outcome.Budget`) in the form
    the hot loops test: a skill call needs only ``steps >= cap`` and a loop iteration
    only ``iterations >= fcap`` to know no budget is near; past them, :meth:`skill_stop`
    and :meth:`spend` check every unit in the interpreter's order.  Simulator steps are
    the world's counter, or the skill calls for a world without one."""

    __slots__ = ("horizon", "fuel", "max_depth", "sim_steps", "counter", "seconds", "deadline", "cap", "fcap")

    def __init__(self, horizon: int, fuel: int, budget: Budget, world, spent_seconds: float = 0.0):
        self.horizon, self.fuel, self.max_depth = horizon, fuel, budget.max_depth
        self.sim_steps, self.seconds = budget.sim_steps, budget.seconds
        self.counter = hasattr(world, "sim_steps")
        self.deadline = None if budget.seconds is None else time.perf_counter() + budget.seconds - spent_seconds
        cap = self.horizon
        if self.sim_steps is not None:
            cap = 0 if self.counter else min(cap, self.sim_steps)
        self.cap = 0 if self.deadline is not None else cap
        self.fcap = 0 if self.deadline is not None else self.fuel

    @property
    def exact_steps(self) -> bool:
        """Whether ``cap`` alone bounds the skill calls (no counter, no clock), as
        :class:`CycleWatch` needs to skip rounds of a loop."""
        return self.deadline is None and not (self.counter and self.sim_steps is not None)

    def elapsed(self) -> float:
        """Seconds the run has taken (resumed ones: with their prefix); 0.0 untimed, as
        the clock is read only under a ``seconds`` budget."""
        return 0.0 if self.deadline is None else time.perf_counter() - self.deadline + self.seconds

    def skill_stop(self, world, steps: int) -> Status | None:
        """The budget that stops a skill call after ``steps`` calls, if any."""
        if steps >= self.horizon:
            return Status.HORIZON
        if self.sim_steps is not None and (world.sim_steps if self.counter else steps) >= self.sim_steps:
            return Status.SIM_STEPS
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            return Status.SECONDS
        return None

    def spend(self, run) -> None:
        """One unit of ``run``'s fuel (a loop iteration or a call); raises :class:`_Halt`
        when fuel or time is out."""
        if run.iterations >= self.fuel:
            raise _Halt(Status.FUEL)
        run.iterations += 1
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            raise _Halt(Status.SECONDS)


# ----- loop cycles -------------------------------------------------------------------------


class CycleWatch:
    """Brent's cycle detection over one loop activation's iteration boundaries.

    A loop whose body is unchanged and that comes back to a state it had at an
    earlier boundary, with the same total reward, repeats that stretch of
    iterations until a budget stops it: the world, the reward and the program are
    the same each time round.  So whole rounds are skipped by adding their skill
    calls and iterations to the counters (never past a budget), and execution goes
    on as usual into the round that hits the budget: the result is exactly that of
    running every iteration.  Watching starts after ``START`` iterations, so loops
    that end soon pay one comparison per iteration at most.
    """

    START = 4
    __slots__ = ("probe", "state", "n", "mark_at", "mark")

    def __init__(self, probe, state):
        self.probe, self.state = probe, state
        self.n = 0
        self.mark_at = self.START
        self.mark = None

    def boundary(self, run, body) -> "CycleWatch | None":
        """Called after each iteration; returns None once it has skipped (stop watching)."""
        self.n += 1
        if self.n < self.START:
            return self
        world = run.world
        mark = self.mark
        if (
            mark is not None
            and self.probe(world) == mark[0]
            and run.reward == mark[2]
            and body is mark[5]
            and self.state(world) == mark[1]
        ):
            ds, di = run.steps - mark[3], run.iterations - mark[4]
            rounds = (run.limits.fuel - run.iterations) // di
            if ds:
                rounds = min(rounds, (run.cap - run.steps) // ds)
            run.steps += rounds * ds
            run.iterations += rounds * di
            return None
        if self.n == self.mark_at:
            self.mark = (self.probe(world), self.state(world), run.reward, run.steps, run.iterations, body)
            self.mark_at *= 2
        return self


# ----- REDUCE ----------------------------------------------------------------------------


class Reducer:
    """One execution of REDUCE on a world: runs the program and rewrites it by the rules."""

    def __init__(
        self,
        world,
        skills: dict[str, Callable],
        alpha: Callable,
        mask: int,
        limits: Limits,
        next_hole: int = 0,
        cycles=None,
        noop_state: Callable | None = None,
        keep_merges: bool = True,
        return_merge: bool = False,
    ):
        self.world = world
        self.limits, self.cap, self.fcap = limits, limits.cap, limits.fcap
        if not limits.exact_steps:
            cycles = None
        self.return_merge = return_merge
        """IF-MERGE-FAIL falls back on :func:`return_join` (set for a closed solved hole)."""
        self.cycles = cycles
        self.noop_state = noop_state
        self.undo = None
        """(state key, reward) before the action just run, when the next one is fresh."""
        self.keep_merges = keep_merges
        self.merge_points: list[tuple] = []
        """For each pending conditional being run, innermost last: the statements after
        it (its S2), where IF-MERGE may merge the last action of its body."""
        self.skills = skills
        self.alpha = alpha
        self.mask = mask
        self.next_hole = next_hole
        self.steps = 0
        self.iterations = 0
        self.reward = 0.0
        self.bits = alpha(world)  # all predicates: sketch conditions may use any
        self.hole: int | None = None
        self.status: Status | None = None

    def state(self) -> Conjunction:
        """alpha(sigma) over the task's predicates."""
        return Conjunction(self.mask, self.bits & self.mask)

    def holds(self, lit: Lit) -> bool:
        return bool(self.bits >> lit[0] & 1) == lit[1]

    # -- actions ----------------------------------------------------------------------
    def action(self, c: Act, enumerated: bool = True) -> tuple[object, int]:
        """Run action ``c`` by the rules of Fig. 9.  With ``noop_state``, an action run for
        the first time (``enumerated``: fresh from EXPAND) that changes neither the world
        nor the reward, or that undoes the action just before it (``turnLeft(); turnRight()``),
        is pruned (ACTION-NOOP, an extension): no seed justifies it there.  Not so an
        action in a pending conditional's body that IF-MERGE may merge with an action of
        the conditional's S2: there it is the branch rejoining the main path, and the
        merged action does run on other iterations (CleanHouse's wall follower gets
        ``if (not frontIsClear()) { turnRight(); } move();`` from a ``move()`` into the
        wall of a corner)."""
        undo, self.undo = self.undo, None
        bits = self.bits
        pre = c.pre
        if pre is not None and (bits ^ pre.value) & pre.care:  # phi(sigma) fails: ACTION-LAZYBRANCH
            branch = action_lazybranch(c, bits, self.next_hole)
            self.next_hole += 1
            self.hole = branch.then[0].id
            return branch, STOP
        if c.name == "return":
            self.status = Status.RETURNED
            if c.pre is None:
                c = Act(c.name, c.args, self.state(), None)
            return c, END
        world = self.world
        f = self.skills[c.name]
        if self.steps >= self.cap and type(f) is not ProcedureSkill:  # a procedure's budgets: call_procedure
            stop = self.limits.skill_stop(world, self.steps)
            if stop is not None:
                self.status = stop
                return c, END
        noop = self.noop_state if enumerated and pre is None else None
        if noop is not None:
            key, reward = noop(world), self.reward
        if type(f) is ProcedureSkill:
            inner = _Plain(world, self.skills, self.alpha, self.limits, False, self.cycles)
            inner.steps, inner.iterations, inner.reward = self.steps, self.iterations, self.reward
            ended = call_procedure(inner, f, c.args)
            self.steps, self.iterations, self.reward = inner.steps, inner.iterations, inner.reward
            if ended is not None and ended is not Status.TERMINATED:
                self.bits = self.alpha(world)
                self.status = ended
                return c, END
        else:
            self.reward += f(world, *c.args)
            self.steps += 1
        if noop is not None and not world.done:
            after = noop(world)
            if ((self.reward == reward and after == key) or (undo is not None and undo == (after, self.reward))) \
                    and not self._merge_point(c):
                return c, PRUNE
        after_bits = self.alpha(world)
        self.bits = after_bits
        if pre is None:
            c = action_hoare(c, Conjunction(self.mask, bits & self.mask), self.state())
        else:
            post = c.post
            if post is None or (after_bits ^ post.value) & post.care:  # ACTION-MONITOR fails
                c = action_widen(c, self.state())
        if world.done:
            self.status = Status.TERMINATED
            return c, END
        return c, OK

    def _merge_point(self, c: Act) -> bool:
        """Whether IF-MERGE may merge ``c`` into the S2 of the innermost pending conditional."""
        return bool(self.merge_points) and any(type(s) is Act and s.same_action(c) for s in self.merge_points[-1])

    # -- sequences (COMP1 / COMP2) -------------------------------------------------------
    def seq(self, stmts: tuple) -> tuple[tuple, int]:
        cur = stmts  # the statements; copied to a list on the first change
        copied = False
        i = 0
        while i < len(cur):
            s = cur[i]
            t = type(s)
            if t is Act:
                undo = None
                if self.noop_state is not None and i + 1 < len(cur):
                    nxt = cur[i + 1]
                    if type(nxt) is Act and nxt.pre is None:  # a fresh action follows s
                        undo = (self.noop_state(self.world), self.reward)
                new, sig = self.action(s)
                if undo is not None and sig == OK:
                    self.undo = undo
                if sig == STOP and type(new) is If:  # ACTION-LAZYBRANCH: the if goes before c
                    out = list(cur)
                    out.insert(i, new)
                    return tuple(out), STOP
            elif t is If:
                if s.pending:
                    if not copied:
                        cur, copied = list(cur), True
                    sig, i = self.pending_if(cur, i)
                    if sig == OK:
                        continue
                    return tuple(cur), sig
                new, sig = self.if_(s)
            elif t is While:
                new, sig = self.while_(s)
            elif t is Hole:
                self.hole = s.id
                return tuple(cur), STOP
            else:  # Skip: a completed block
                if i == len(cur) - 1:
                    return tuple(cur), SKIP
                if not copied:
                    cur, copied = list(cur), True
                del cur[i]
                continue
            if new is not s:
                if not copied:
                    cur, copied = list(cur), True
                cur[i] = new
            if sig != OK:  # COMP1: S1 stopped (hole, end, prune); S2 is not run
                return tuple(cur), sig
            i += 1  # COMP2: go on with S2
        return (tuple(cur) if copied else cur), OK

    # -- conditionals ----------------------------------------------------------------------
    def if_(self, s: If) -> tuple[If, int]:
        before = self.bits
        if self.holds(s.cond):  # IF-T
            then, sig = self.seq(s.then)
            new = If(s.cond, then, s.orelse, False, (), s.pre, s.post)
        else:  # IF-F
            orelse, sig = self.seq(s.orelse)
            new = If(s.cond, s.then, orelse, False, (), s.pre, s.post)
        if sig == OK:
            pre, post = compound_hoare_widen(s.pre, s.post, Conjunction(self.mask, before & self.mask), self.state())
            if new.then is s.then and new.orelse is s.orelse and pre is s.pre and post is s.post:
                return s, sig
            new = If(new.cond, new.then, new.orelse, False, (), pre, post)
        return new, sig

    def pending_if(self, out: list, i: int) -> tuple[int, int]:
        """A lazily added ``if (b) {S1}; S2``: IF-ERASE, IF-MERGE(-FAIL), or run it as IF-T/IF-F.

        Rewrites ``out`` in place and returns (signal, index to continue at).
        """
        s: If = out[i]
        if not self.holds(s.cond):
            return OK, i + 1  # IF-F on an if without else: S2 runs next
        rest = tuple(out[i + 1 :])
        if if_erase_applies(s, rest):
            c2 = rest[0]
            before = self.state()
            _, sig = self.action(Act(c2.name, c2.args), enumerated=False)
            out[i : i + 2] = [if_erase(s.then[0], c2, before, self.state())]
            if sig != OK:
                return sig, i
            return OK, i + 1
        if self.noop_state is None or not self.keep_merges:
            then, sig = self.seq(s.then)
        else:
            self.merge_points.append(rest)
            then, sig = self.seq(s.then)
            self.merge_points.pop()
        if sig == SKIP:
            merged = if_merge(s.cond, then, rest)
            if merged is not None:
                out[i:] = merged  # IF-MERGE: S1 and the merge action ran; S2'' is next
                return OK, i + 2
            merged = return_join(s.cond, then, rest, self.state()) if self.return_merge else None
            if merged is None:  # IF-MERGE-FAIL
                return PRUNE, i
            out[i:] = merged  # S1 ran; the return is next
            return OK, i + 1
        out[i] = If(s.cond, then, s.orelse, True, s.options if then == s.then else (), s.pre, s.post)
        return sig, i

    # -- loops -------------------------------------------------------------------------------
    def while_(self, s: While) -> tuple[While, int]:
        before = self.bits
        body = s.body
        watch = CycleWatch(*self.cycles) if self.cycles is not None else None
        while self.holds(s.cond):  # WHILE-T (WHILE-F ends the loop: WHILE-SKIP if never entered)
            if self.iterations >= self.fcap:
                try:
                    self.limits.spend(self)
                except _Halt as h:
                    self.status = h.status
                    return While(s.cond, body, s.pre, s.post), END
            else:
                self.iterations += 1
            body, sig = self.seq(body)
            if sig == SKIP:
                body = body[:-1]
                if while_synth_prunes(self.holds(s.cond)):  # WHILE-SYNTH
                    return While(s.cond, body, s.pre, s.post), PRUNE
            elif sig != OK:  # WHILE-SKETCH1 / WHILE-SKETCH2: the body became a new sketch
                return While(s.cond, body, s.pre, s.post), sig
            if watch is not None:
                watch = watch.boundary(self, body)
        pre, post = s.pre, s.post
        pre, post = compound_hoare_widen(pre, post, Conjunction(self.mask, before & self.mask), self.state())
        if body is s.body and pre is s.pre and post is s.post:
            return s, OK
        return While(s.cond, body, pre, post), OK


class Reduced:
    """The result of REDUCE: the new program (None if pruned) and where execution ended."""

    __slots__ = ("program", "status", "hole", "reward", "steps", "world", "iterations", "seconds", "log")

    def __init__(self, program, status, hole, reward, steps, world, iterations=0, seconds=0.0, log=None):
        self.program, self.status, self.hole, self.reward, self.steps, self.world = (
            program, status, hole, reward, steps, world)
        self.iterations, self.seconds = iterations, seconds
        self.log = log
        """The skill calls that reached ``world``, for a world that cannot copy (see :func:`resume_plain`)."""

    @property
    def partial(self) -> bool:
        """True when execution stopped at a hole: sigma' = (bottom, ??)."""
        return self.hole is not None


_NO_BUDGET = Budget()


def limits(horizon: int, fuel: int, budget: Budget | None, world, spent_seconds: float = 0.0) -> Limits:
    """The run's :class:`Limits`: ``horizon`` and ``fuel``, and ``budget``'s other units
    (simulator steps, seconds, depth; by default none but the depth limit)."""
    return Limits(horizon, fuel, budget or _NO_BUDGET, world, spent_seconds)


def reduce(program: Program, world, skills, alpha, mask, horizon, fuel, cycles=None, noop_state=None,
           keep_merges: bool = True, return_merge: bool = False, budget: Budget | None = None) -> Reduced:
    """REDUCE(sigma, epsilon): execute ``program`` from ``world``, applying the rules.

    Budgets stop it as they stop the interpreter (see :func:`limits`), with the same status.

    ``cycles`` is the domain's :meth:`~pbrlang.domains.base.Domain.cycle_keys`: with
    them, a loop that returns to an earlier state skips ahead (:class:`CycleWatch`).
    ``noop_state`` (an exact state key, e.g. ``cycles[1]``) prunes enumerated actions
    that do nothing (see :meth:`Reducer.action`), except, with ``keep_merges``, one that
    IF-MERGE may merge.  ``return_merge``: IF-MERGE may rejoin at a ``return``
    (:func:`return_join`).
    """
    r = Reducer(world, skills, alpha, mask, limits(horizon, fuel, budget, world), program.next_hole, cycles,
                noop_state, keep_merges, return_merge)
    body, sig = r.seq(program.body)
    if sig == PRUNE:
        return Reduced(None, None, None, r.reward, r.steps, world)
    if sig == SKIP:
        body = body[:-1]
        sig = OK
    status = Status.HOLE if sig == STOP else (r.status if sig == END else Status.FINISHED)
    new = Program(body, r.next_hole)
    return Reduced(new, status, r.hole if sig == STOP else None, r.reward, r.steps, world, r.iterations)


class _Halt(Exception):
    def __init__(self, status: Status, hole: int | None = None):
        self.status, self.hole = status, hole


class _Plain:
    """The plain semantics, fast: no rewriting, alpha(sigma) computed only when a condition needs it."""

    __slots__ = ("world", "skills", "alpha", "limits", "cap", "fcap", "transparent", "steps", "iterations", "depth",
                 "reward", "bits", "cycles")

    def __init__(self, world, skills, alpha, limits: Limits, transparent, cycles=None):
        self.world, self.skills, self.alpha = world, skills, alpha
        self.cycles = cycles if limits.exact_steps else None
        self.limits, self.cap, self.fcap, self.transparent = limits, limits.cap, limits.fcap, transparent
        self.steps = self.iterations = self.depth = 0
        self.reward = 0.0
        self.bits = None

    def holds(self, lit: Lit) -> bool:
        bits = self.bits
        if bits is None:
            bits = self.bits = self.alpha(self.world)
        return bool(bits >> lit[0] & 1) == lit[1]

    def seq(self, stmts: tuple) -> None:
        for s in stmts:
            t = type(s)
            if t is Act:
                if s.name == "return":
                    raise _Halt(Status.RETURNED)
                world = self.world
                f = self.skills[s.name]
                if self.steps >= self.cap and type(f) is not ProcedureSkill:
                    stop = self.limits.skill_stop(world, self.steps)
                    if stop is not None:
                        raise _Halt(stop)
                if type(f) is ProcedureSkill:
                    self.bits = None
                    ended = call_procedure(self, f, s.args)
                    self.bits = None
                    if ended is not None:
                        raise _Halt(ended)
                    continue
                self.reward += f(world, *s.args)
                self.steps += 1
                self.bits = None
                if world.done:
                    raise _Halt(Status.TERMINATED)
            elif t is While:
                self.loop(s)
            elif t is If:
                if s.pending:
                    if self.holds(s.cond) and not (self.transparent and s.options):
                        self.seq(s.then)
                else:
                    self.seq(s.then if self.holds(s.cond) else s.orelse)
            elif t is Hole:
                raise _Halt(Status.HOLE, s.id)
            # Skip: nothing to do

    def loop(self, s: While) -> None:
        """WHILE-T / WHILE-F: iterate while the condition holds (checked first)."""
        index, positive = s.cond
        body = s.body
        watch = CycleWatch(*self.cycles) if self.cycles is not None else None
        while True:
            bits = self.bits
            if bits is None:
                bits = self.bits = self.alpha(self.world)
            if bool(bits >> index & 1) != positive:
                break
            if self.iterations >= self.fcap:
                self.limits.spend(self)
            else:
                self.iterations += 1
            self.seq(body)
            if watch is not None:
                watch = watch.boundary(self, body)

    def resume(self, chain: list) -> None:
        """Go on from a position: ``chain`` holds ``(stmts, i)`` from the outermost
        sequence inwards, each ``stmts[i]`` enclosing the next; execution starts at
        the innermost ``stmts[i]`` and then finishes every enclosing block and loop."""
        stmts, i = chain[-1]
        self.seq(stmts[i:])
        for stmts, i in reversed(chain[:-1]):
            s = stmts[i]
            if type(s) is While:
                self.loop(s)
            self.seq(stmts[i + 1 :])


def run_plain(program: Program, world, skills, alpha, mask, horizon, fuel, transparent: bool = False,
              cycles=None, budget: Budget | None = None) -> Reduced:
    """The plain semantics of Fig. 8 on a synthesizer program (holes stop; nothing changes).

    ``transparent`` runs a conditional that ACTION-LAZYBRANCH has just added (its body
    still the first hole) as if it were not there: what EVAL scores it by (see complete.py).
    For a world that cannot copy, the run records its skill calls (``Reduced.log``).
    """
    log = None if can_copy(world) else []
    if log is not None:
        skills = _logging(skills, log)
    lim = limits(horizon, fuel, budget, world)
    r = _Plain(world, skills, alpha, lim, transparent, cycles)
    try:
        r.seq(program.body)
        status, hole = Status.FINISHED, None
    except _Halt as h:
        status, hole = h.status, h.hole
    return Reduced(program, status, hole, r.reward, r.steps, world, r.iterations, lim.elapsed(), log)


def resume_plain(program: Program, chain: list, stopped: Reduced, skills, alpha, horizon, fuel, cycles=None,
                 budget: Budget | None = None, restart: Callable | None = None) -> Reduced:
    """The plain run of ``program`` from where ``stopped`` (another program's run) halted.

    ``stopped`` halted at a hole whose position ``chain`` gives in ``program`` (see
    :meth:`_Plain.resume`); ``program`` must agree with the stopped program on every
    statement that run executed (:func:`~pbrlang.synth.program.plain_equal_outside`).
    Then the result is exactly that of running ``program`` from the initial state.

    The run goes on in a copy of ``stopped.world``; where the world cannot copy, in
    ``restart()`` (the initial world of the same seed) after replaying ``stopped.log``:
    the same state, since reset and skills are deterministic.
    """
    if stopped.log is None:
        world, log = stopped.world.copy(), None
    else:
        if restart is None:
            raise ValueError("resuming a run whose world cannot copy needs restart()")
        world, log = restart(), list(stopped.log)
        for f, args in log:
            f(world, *args)
        skills = _logging(skills, log)
    lim = limits(horizon, fuel, budget, world, stopped.seconds)
    r = _Plain(world, skills, alpha, lim, False, cycles)
    r.reward, r.steps, r.iterations = stopped.reward, stopped.steps, stopped.iterations
    try:
        r.resume(chain)
        status, hole = Status.FINISHED, None
    except _Halt as h:
        status, hole = h.status, h.hole
    return Reduced(program, status, hole, r.reward, r.steps, world, r.iterations, lim.elapsed(), log)


def _logging(skills: dict, log: list) -> dict:
    """``skills`` with each skill call appended to ``log`` as ``(function, args)``
    (a library procedure's calls too: its body calls through this table)."""
    def logged(f):
        def call(world, *args):
            log.append((f, args))
            return f(world, *args)
        return call

    return {name: f if type(f) is ProcedureSkill else logged(f) for name, f in skills.items()}
