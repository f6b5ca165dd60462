"""Task files (``tasks/<domain>/<name>.toml``): what to synthesize, with what, and how hard to try.

Example::

    env = "karel-fourcorners"
    sketch = "while (not present(marker)) { ??C1 } ??C2"
    actions = ["move", "turnLeft", "turnRight", "put(marker)", "pickUp(marker)", "return"]
    threshold = 1.0
    train_seeds = 5
    eval_seeds = 1000
    lambda = 0.04
    time_budget_s = 60

    [env_args]
    size = 12

A bad file — a TOML syntax error, an unknown key, a wrong type, a predicate or
action the domain lacks — is a :class:`PbrError` naming the file, the key and
what is allowed (the CLI exits with 2).
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from pbrlang.domains.base import UnknownDomain, make
from pbrlang.lang.errors import Diagnostic, PbrError
from pbrlang.lang.signature import Signature


@dataclass(frozen=True)
class Task:
    """One synthesis task, as read from a task file."""

    env: str
    """Registered domain id, e.g. ``karel-harvester``."""
    name: str = ""
    """Name of the outputs (``<out_dir>/<name>.pbr`` and ``.json``); default: the file's stem."""
    env_args: dict[str, Any] = field(default_factory=dict)
    """Domain settings, e.g. ``{size = 12}``."""
    sketch: str | None = None
    """A loop sketch in .pbr syntax (``??C`` holes) for PBR_Prog; none: full PBR searches for one."""
    predicates: tuple[str, ...] | None = None
    """Predicates the synthesizer may use in conditions and annotations: names (every
    ground instance) or ground calls like ``present(marker)``; default: all of the domain's."""
    actions: tuple[str, ...] | None = None
    """Actions it may enumerate: skill names, ground calls like ``put(marker)``, and
    ``return``; default: every ground skill and ``return``."""
    library: str | None = None
    """A directory of procedures (relative to the task file) offered as actions, e.g. the
    procedures earlier tasks of a curriculum were lifted to; list them in ``actions``
    like skills: ``skill_1(marker)``."""
    procedures: tuple[str, ...] | None = None
    """In a curriculum: the library procedures this step is offered (by name, e.g.
    ``["findobject"]``); default: every procedure in the library."""
    threshold: float = 1.0
    """Reward threshold xi: a program reaching it on a seed solves that seed."""
    train_seeds: int = 5
    """N: the number of training seeds (the paper uses 5)."""
    validation_seeds: int = 0
    """Extra seeds checked once the N training seeds pass; the first one that fails
    joins the training seeds and the search continues (0: the paper's setting)."""
    validation_env_args: dict[str, Any] = field(default_factory=dict)
    """Env args that differ for the validation worlds, e.g. ``{size = 12}``: programs are
    checked (and counterexamples trained on) in larger worlds than the training seeds'."""
    validation_envs: tuple[str, ...] = ()
    """Other domains (ids, default settings, the same signature) that each add
    ``validation_seeds`` validation worlds, checked after the task's own: a procedure that
    a later task calls in another layout is validated there too."""
    eval_seeds: int = 1000
    """Seeds 0..eval_seeds-1 on which the final program is evaluated."""
    lam: float = 0.04
    """lambda: the weight of structural cost in the queue priority reward - lambda * COST."""
    cost_only: bool = False
    """Rank the queue by structural cost alone (Table 7's "cost only"; lambda is ignored)."""
    eval_scope: str = "all"
    """Seeds EVAL averages over when ranking candidates: ``all`` N training seeds
    (Algorithm 1), or ``progress``: only the seeds up to the one being searched."""
    time_budget_s: float = 600.0
    """Wall-clock budget for the search, in seconds."""
    max_candidates: int = 5_000_000
    """Budget on candidate programs executed (REDUCE calls after an expansion)."""
    horizon: int | None = None
    """Skill calls per episode; default: the domain's horizon."""
    nontermination_penalty: float = 0.1
    """Subtracted from the reward of a run that hits a budget instead of terminating (§5)."""
    cp: float = 0.5
    """C_p, PBR_Sket's UCT exploration constant (§4.2)."""
    sim_candidates: int = 1000
    """PBR_Prog candidates per MCTS simulation; a leaf sampled again resumes its queue."""
    max_loops: int = 3
    """Loops a sketch may have."""
    nested_loops: bool = True
    """Whether a sketch's loop may open inside another's body (off: a sequence of loops)."""
    mcts_batch: int = 2
    """MCTS iterations per round, whose leaves run in parallel (a setting, not the
    worker count, so every machine gets the same program for a seed)."""
    leading_hole: bool = False
    """Eq. 5's ``??C`` before each loop; off: loops start their block, as in the
    paper's sketches (docs/synthesis.md)."""
    widening: float = 0.0
    """PBR_Sket's progressive widening exponent: a sketch node with N visits has at
    most ceil(N ** widening) children; 0: all children first, as in §4.2."""
    noop_keeps_merges: bool = True
    """ACTION-NOOP spares a fresh action that IF-MERGE may merge (docs/synthesis.md)."""
    restart_candidates: int = 0
    """Restart an unsolved search from other training seeds after this many candidates,
    then after ``restart_growth`` times as many each time (or by ``restart_schedule``),
    within the time budget (0: one search; see
    :func:`~pbrlang.synth.driver.run_attempts`)."""
    restart_growth: float = 2.0
    """The factor by which each restart's candidate budget grows (1: equal attempts, for
    a step whose search either finishes quickly or stalls, whatever the training seeds)."""
    restart_schedule: str = "geometric"
    """``geometric``: attempt k gets ``restart_growth ** k`` times ``restart_candidates``;
    ``luby``: ``luby(k + 1)`` times (1, 1, 2, 1, 1, 2, 4, ...), for a step whose draws of
    training seeds solve it in widely different numbers of candidates (see
    :func:`~pbrlang.synth.driver.attempt_limit`)."""
    parallel_restarts: bool | None = None
    """Run the restart attempts side by side, one per worker (each attempt's search
    serial), instead of one after another with the workers sharing each search; unset:
    for equal attempts (``restart_growth = 1``) and Luby's (see
    :func:`~pbrlang.synth.driver.parallel_restarts`).  The program is the same."""
    return_merge: bool = False
    """IF-MERGE may rejoin a solved branch at a later ``return`` (an extension; see
    :attr:`~pbrlang.synth.complete.SearchConfig.return_merge`)."""
    plain_pass: bool = False
    """Move on from a seed the best program's plain run solves even where REDUCE adds a
    conditional (an extension; see :attr:`~pbrlang.synth.complete.SearchConfig.plain_pass`)."""
    mcts_backup: str = "mean"
    """PBR_Sket's R_u in UCT: ``mean`` of the q backed up through a node (§4.2) or
    their ``max`` (an extension, for sparse rewards)."""
    prune_start_loops: bool = False
    """PBR_Sket leaves out a loop that would open the program when its condition holds
    in no training start (an extension; off: as in §4.2)."""
    mcts_stall: float = 1.0
    """PBR_Sket's stall discount gamma (an extension; 1: off, as in §4.2): a leaf whose
    q has not risen for k simulations in a row backs up ``q * gamma**k``."""
    out_dir: str = "out"
    """Directory for the program and its record, relative to the task file's directory
    unless absolute (the CLI's --out overrides it)."""
    path: str = ""
    """The file this task was read from."""

    def ground_actions(self, sig: Signature) -> tuple[tuple[str, tuple[str, ...]], ...]:
        """The action space: ``(name, args)`` pairs, ``("return", ())`` for return."""
        all_ground = sig.ground_skills()
        if self.actions is None:
            return all_ground + (("return", ()),)
        out: list[tuple[str, tuple[str, ...]]] = []
        for spec in self.actions:
            name, args = _split_call(spec)
            if name == "return" and not args:
                out.append(("return", ()))
            elif args is None:
                out += [g for g in all_ground if g[0] == name]
            else:
                out.append((name, args))
        return tuple(dict.fromkeys(out))

    def predicate_mask(self, sig: Signature) -> int:
        """The bits of alpha(sigma) this task's DSL uses."""
        ground = sig.ground_predicates()
        if self.predicates is None:
            return (1 << len(ground)) - 1
        mask = 0
        for spec in self.predicates:
            name, args = _split_call(spec)
            for i, (n, a) in enumerate(ground):
                if n == name and (args is None or a == args):
                    mask |= 1 << i
        return mask

    def library_dir(self) -> Path | None:
        if self.library is None:
            return None
        p = Path(self.library)
        return p if p.is_absolute() or not self.path else Path(self.path).parent / p

    def output_dir(self) -> Path:
        p = Path(self.out_dir)
        return p if p.is_absolute() or not self.path else Path(self.path).parent / p


_CALL = re.compile(r"^\s*([A-Za-z_]\w*)\s*(?:\(\s*([^)]*)\))?\s*$")


def _split_call(spec: str) -> tuple[str, tuple[str, ...] | None]:
    m = _CALL.match(spec)
    if not m:
        raise ValueError(spec)
    name, args = m.group(1), m.group(2)
    if args is None:
        return name, None
    return name, tuple(a.strip() for a in args.split(",") if a.strip())


_KEYS = {f.name: f for f in fields(Task) if f.name != "path"}
_ALIASES = {"lambda": "lam"}
_TYPES: dict[str, tuple[type, ...]] = {
    "env": (str,),
    "name": (str,),
    "env_args": (dict,),
    "sketch": (str,),
    "library": (str,),
    "predicates": (list,),
    "actions": (list,),
    "procedures": (list,),
    "threshold": (int, float),
    "train_seeds": (int,),
    "eval_seeds": (int,),
    "validation_seeds": (int,),
    "validation_env_args": (dict,),
    "validation_envs": (list,),
    "lam": (int, float),
    "eval_scope": (str,),
    "cost_only": (bool,),
    "time_budget_s": (int, float),
    "max_candidates": (int,),
    "horizon": (int,),
    "nontermination_penalty": (int, float),
    "out_dir": (str,),
    "cp": (int, float),
    "sim_candidates": (int,),
    "max_loops": (int,),
    "mcts_batch": (int,),
    "leading_hole": (bool,),
    "widening": (int, float),
    "mcts_backup": (str,),
    "mcts_stall": (int, float),
    "prune_start_loops": (bool,),
    "nested_loops": (bool,),
    "noop_keeps_merges": (bool,),
    "return_merge": (bool,),
    "plain_pass": (bool,),
    "restart_candidates": (int,),
    "restart_growth": (int, float),
    "restart_schedule": (str,),
    "parallel_restarts": (bool,),
}


def _key_position(source: str, key: str) -> tuple[int | None, int | None]:
    m = re.search(rf"^[ \t]*{re.escape(key)}[ \t]*=", source, re.M)
    if not m:
        return None, None
    line = source.count("\n", 0, m.start()) + 1
    return line, m.start() - (source.rfind("\n", 0, m.start()) + 1) + 1 + (len(m.group(0)) - len(m.group(0).lstrip()))


def _err(path: str, source: str, key: str | None, message: str, hint: str | None = None) -> PbrError:
    line, col = _key_position(source, key) if key else (None, None)
    return PbrError(Diagnostic(message, path, line, col, source, hint))


def load_task(path: str | Path) -> Task:
    """Read and validate a task file (names against the domain are checked by :func:`check_task`)."""
    path = str(path)
    try:
        source = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PbrError(Diagnostic("no such task file", path)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise PbrError(Diagnostic(f"cannot read task file: {e}", path)) from None
    try:
        raw = tomllib.loads(source)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"line (\d+), column (\d+)", str(e))
        line, col = (int(m.group(1)), int(m.group(2))) if m else (None, None)
        raise PbrError(Diagnostic(f"TOML syntax error: {str(e).split(' (at')[0]}", path, line, col, source)) from None
    values: dict[str, Any] = {}
    for key, value in raw.items():
        name = _ALIASES.get(key, key)
        if name not in _KEYS:
            allowed = ", ".join(sorted(set(_KEYS) - {"lam"} | {"lambda"}))
            raise _err(path, source, key, f"unknown key {key!r}", f"allowed keys: {allowed}")
        want = _TYPES[name]
        if (isinstance(value, bool) and bool not in want) or not isinstance(value, want):
            names = {"str": "a string", "int": "an integer", "float": "a number", "dict": "a table", "list": "a list",
                     "bool": "true or false"}
            kinds = "a number" if float in want else " or ".join(names[t.__name__] for t in want)
            raise _err(path, source, key, f"{key!r} must be {kinds}, not {type(value).__name__} {value!r}")
        if name == "procedures":
            if not all(isinstance(v, str) and v.isidentifier() for v in value):
                raise _err(path, source, key, f"{key!r} must be a list of procedure names")
            value = tuple(value)
        if name == "validation_envs":
            if not all(isinstance(v, str) for v in value):
                raise _err(path, source, key, f"{key!r} must be a list of domain ids")
            value = tuple(value)
        if name in ("predicates", "actions"):
            if not all(isinstance(v, str) for v in value):
                raise _err(path, source, key, f"{key!r} must be a list of strings")
            for v in value:
                try:
                    _split_call(v)
                except ValueError:
                    raise _err(path, source, key, f"{v!r} in {key!r} is not a name or a call like present(marker)") from None
            value = tuple(value)
        values[name] = value
    if "env" not in values:
        raise _err(path, source, None, "missing key 'env' (the domain id, e.g. env = \"karel-harvester\")")
    if values.get("eval_scope", "all") not in ("all", "progress"):
        raise _err(path, source, "eval_scope", "'eval_scope' must be \"all\" or \"progress\"")
    if values.get("mcts_backup", "mean") not in ("mean", "max"):
        raise _err(path, source, "mcts_backup", "'mcts_backup' must be \"mean\" or \"max\"")
    if not 0 < values.get("mcts_stall", 1.0) <= 1:
        raise _err(path, source, "mcts_stall", "'mcts_stall' must be in (0, 1] (1: no stall discount)")
    for k in ("train_seeds", "eval_seeds", "max_candidates", "sim_candidates", "mcts_batch"):
        if k in values and values[k] < 1:
            raise _err(path, source, k, f"{k!r} must be at least 1")
    if values.get("restart_schedule", "geometric") not in ("geometric", "luby"):
        raise _err(path, source, "restart_schedule", "'restart_schedule' must be \"geometric\" or \"luby\"")
    if values.get("restart_growth", 2.0) < 1:
        raise _err(path, source, "restart_growth", "'restart_growth' must be at least 1 (each restart as large or larger)")
    for k in ("max_loops", "restart_candidates"):
        if values.get(k, 0) < 0:
            raise _err(path, source, k, f"{k!r} must be at least 0")
    values.setdefault("name", Path(path).stem)
    return Task(path=path, **values)


def check_task(task: Task, sig: Signature) -> None:
    """Every predicate and action the task names must exist in the domain, with the right
    objects; every validation domain must exist and share the domain's own signature
    (``sig`` may add library procedures)."""
    source = Path(task.path).read_text(encoding="utf-8") if task.path and Path(task.path).exists() else ""
    own = make(task.env).signature if task.validation_envs else None
    for env in task.validation_envs:
        try:
            other = make(env)
        except UnknownDomain:
            raise _err(task.path, source, "validation_envs", f"unknown domain {env!r} in 'validation_envs'",
                       "see `pbrlang envs`") from None
        if other.signature != own:
            raise _err(task.path, source, "validation_envs",
                       f"{env!r} in 'validation_envs' has another signature than {task.env}")
    ground_p = sig.ground_predicates()
    for spec in task.predicates or ():
        name, args = _split_call(spec)
        if not any(n == name and (args is None or a == args) for n, a in ground_p):
            allowed = ", ".join(sorted({n for n, _ in ground_p}))
            raise _err(task.path, source, "predicates", f"unknown predicate {spec!r} for {task.env}", f"allowed: {allowed}")
    ground_s = sig.ground_skills()
    for spec in task.actions or ():
        name, args = _split_call(spec)
        if name == "return" and not args:
            continue
        if not any(n == name and (args is None or a == args) for n, a in ground_s):
            allowed = ", ".join(sorted({n for n, _ in ground_s} | {"return"}))
            raise _err(task.path, source, "actions", f"unknown action {spec!r} for {task.env}", f"allowed: {allowed}")


def with_overrides(task: Task, **changes: Any) -> Task:
    return dataclasses.replace(task, **{k: v for k, v in changes.items() if v is not None})
