'''Task files (``tasks/<domain>/<name>.toml``): what to synthesize, with what, and how hard to try.

Example (``tasks/karel/harvester.toml``)::

    # Karel Harvester (LEAPS) with its ground-truth loop sketch.
    preset = "karel"
    env = "karel-harvester"
    sketch = "while (leftIsClear()) { while (present(marker)) { ??C1 } ??C2 } ??C3"

    [validation]
    seeds = 30
    env_args = { size = 12 }

    [output]
    dir = "../../out/karel"

The top of the file says what the problem is: ``env`` (required), ``name``,
``preset``, ``sketch``, ``actions``, ``predicates``, ``library``, ``procedures``,
``threshold``, the episode budgets ``horizon``, ``sim_steps`` and ``seconds``, and the
``[env_args]`` table.  The tables hold how to
search: ``[search]`` (PBR_Prog and the budget), ``[mcts]`` (PBR_Sket),
``[restarts]``, ``[validation]`` and ``[output]``.  Each key is a field of
:class:`Task`; the field's ``metadata["key"]`` says its table, its name in the
file (``[search] lambda`` is ``Task.lam``, ``[restarts] candidates`` is
``Task.restart_candidates``) and the values allowed.  ``preset = "NAME"`` starts
from one of :data:`~pbrlang.synth.presets.PRESETS`; the file's keys override it.

Everything is checked when the file loads, so a search never starts on a task it
cannot run: types, numeric bounds (finite, e.g. ``0 < threshold <= 1``, ``1 <=
[output] eval_seeds <= 1_000_000``), choices, a ``name`` that is a plain name
(letters, digits, ``_``, ``-``: it names the output files), ``env`` and
``[validation] envs`` registered, and every env-arg table accepted by its domain.
A bad file is a :class:`PbrError` at ``file:line:col`` of the offending key that
names the key and what is allowed; a key of the old flat layout is told where it
belongs.  :func:`override` gives command-line settings the same checks.
Predicate and action names are checked against the domain's signature (with any
library procedures) by :func:`check_task`.
'''

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import re
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Callable, NoReturn

from pbrlang.domains.base import BadEnvArg, UnknownDomain, make, registered
from pbrlang.lang.errors import Diagnostic, PbrError
from pbrlang.lang.signature import Signature
from pbrlang.runtime.outcome import Budget
from pbrlang.synth.presets import PRESETS, merge


@dataclass(frozen=True)
class Key:
    """Where a :class:`Task` field lives in a task file, and what it may hold."""

    table: str
    """``""`` for the top of the file, else the table's name."""
    name: str
    """The key in that table (empty: the field's own name)."""
    kind: str
    """``text``, ``name``, ``int``, ``number``, ``bool``, ``choice``, ``table``, or a list:
    ``calls`` (names or ground calls), ``names`` (identifiers), ``ids`` (domain ids), ``files``."""
    lo: float | None = None
    """The least value (for a list: 1, it may not be empty)."""
    hi: float | None = None
    above: bool = False
    """The bound ``lo`` is excluded (``0 < threshold``)."""
    choices: tuple[str, ...] = ()


def top(kind: str, name: str = "", **bounds: Any) -> dict[str, Key]:
    return {"key": Key("", name, kind, **bounds)}


def at(table: str, kind: str, name: str = "", **bounds: Any) -> dict[str, Key]:
    return {"key": Key(table, name, kind, **bounds)}


@dataclass(frozen=True)
class Task:
    """One synthesis task, as read from a task file."""

    env: str = field(metadata=top("text"))
    """Registered domain id, e.g. ``karel-harvester``."""
    name: str = field(default="", metadata=top("name"))
    """Name of the outputs (``<out_dir>/<name>.pbr`` and ``.json``); default: the file's stem."""
    env_args: dict[str, Any] = field(default_factory=dict, metadata=top("table"))
    """Domain settings, e.g. ``{size = 12}``."""
    sketch: str | None = field(default=None, metadata=top("text"))
    """A loop sketch in .pbr syntax (``??C`` holes) for PBR_Prog; none: full PBR searches for one."""
    predicates: tuple[str, ...] | None = field(default=None, metadata=top("calls"))
    """Predicates the synthesizer may use in conditions and annotations: names (every
    ground instance) or ground calls like ``present(marker)``; default: all of the domain's."""
    actions: tuple[str, ...] | None = field(default=None, metadata=top("calls", lo=1))
    """Actions it may enumerate: skill names, ground calls like ``put(marker)``, and
    ``return``; default: every ground skill and ``return``."""
    library: str | None = field(default=None, metadata=top("text"))
    """A directory of procedures (relative to the task file) offered as actions, e.g. the
    procedures earlier tasks of a curriculum were lifted to; list them in ``actions``
    like skills: ``skill_1(marker)``."""
    procedures: tuple[str, ...] | None = field(default=None, metadata=top("names"))
    """In a curriculum: the library procedures this step is offered (by name, e.g.
    ``["findobject"]``); default: every procedure in the library."""
    threshold: float = field(default=1.0, metadata=top("number", lo=0, hi=1, above=True))
    """Reward threshold xi: a program reaching it on a seed solves that seed."""
    train_seeds: int = field(default=5, metadata=at("search", "int", lo=1, hi=1000))
    """N: the number of training seeds (the paper uses 5)."""
    validation_seeds: int = field(default=0, metadata=at("validation", "int", "seeds", lo=0, hi=100_000))
    """Extra seeds checked once the N training seeds pass; the first one that fails
    joins the training seeds and the search continues (0: the paper's setting)."""
    validation_env_args: dict[str, Any] = field(default_factory=dict, metadata=at("validation", "table", "env_args"))
    """Env args that differ for the validation worlds, e.g. ``{size = 12}``: programs are
    checked (and counterexamples trained on) in larger worlds than the training seeds'."""
    validation_envs: tuple[str, ...] = field(default=(), metadata=at("validation", "ids", "envs"))
    """Other domains (ids, default settings, the same signature) that each add
    ``validation_seeds`` validation worlds, checked after the task's own: a procedure that
    a later task calls in another layout is validated there too."""
    validation_rounds: int = field(default=4, metadata=at("validation", "int", "rounds", lo=0, hi=20))
    """How many times a search whose program passes its training and validation seeds
    but misses ``eval_target`` on the evaluation seeds starts again, while budget is
    left, with more validation worlds (at least 100, then twice as many each time); 0:
    never.  Such a program's status is ``overfit`` (see :mod:`~pbrlang.synth.heldout`)."""
    eval_seeds: int = field(default=1000, metadata=at("output", "int", lo=1, hi=1_000_000))
    """Seeds 0..eval_seeds-1 on which the final program is evaluated."""
    eval_target: float | None = field(default=None, metadata=at("output", "number", lo=0, hi=1))
    """The mean evaluation reward that solves the task; default: ``threshold``."""
    lam: float = field(default=0.04, metadata=at("search", "number", "lambda", lo=0, hi=100))
    """lambda: the weight of structural cost in the queue priority reward - lambda * COST."""
    cost_only: bool = field(default=False, metadata=at("search", "bool"))
    """Rank the queue by structural cost alone (Table 7's "cost only"; lambda is ignored)."""
    eval_scope: str = field(default="all", metadata=at("search", "choice", choices=("all", "progress")))
    """Seeds EVAL averages over when ranking candidates: ``all`` N training seeds
    (Algorithm 1), or ``progress``: only the seeds up to the one being searched."""
    time_budget_s: float = field(default=600.0, metadata=at("search", "number", lo=0, hi=7 * 24 * 3600, above=True))
    """Wall-clock budget for the search, in seconds."""
    max_candidates: int = field(default=5_000_000, metadata=at("search", "int", lo=1, hi=10**10))
    """Budget on candidate programs executed (REDUCE calls after an expansion)."""
    horizon: int | None = field(default=None, metadata=top("int", lo=1, hi=1_000_000))
    """Skill calls per episode; default: the domain's horizon."""
    sim_steps: int | None = field(default=None, metadata=top("int", lo=1, hi=10**9))
    """Simulator steps per episode, for domains whose skills run several (closed-loop
    controllers); default: no limit beyond the horizon."""
    episode_seconds: float | None = field(default=None, metadata=top("number", "seconds", lo=0, hi=24 * 3600, above=True))
    """Wall-clock seconds per episode (file key ``seconds``); default: none.  A run it cuts
    short depends on the machine's speed, so a search with it set is not reproducible."""
    nontermination_penalty: float = field(default=0.1, metadata=at("search", "number", lo=0, hi=1))
    """Subtracted from the reward of a run that hits a budget instead of terminating (§5)."""
    cp: float = field(default=0.5, metadata=at("mcts", "number", lo=0, hi=100))
    """C_p, PBR_Sket's UCT exploration constant (§4.2)."""
    sim_candidates: int = field(default=1000, metadata=at("mcts", "int", lo=1, hi=1_000_000))
    """PBR_Prog candidates per MCTS simulation; a leaf sampled again resumes its queue."""
    max_loops: int = field(default=3, metadata=at("mcts", "int", lo=0, hi=10))
    """Loops a sketch may have."""
    nested_loops: bool = field(default=True, metadata=at("mcts", "bool"))
    """Whether a sketch's loop may open inside another's body (off: a sequence of loops)."""
    mcts_batch: int = field(default=2, metadata=at("mcts", "int", "batch", lo=1, hi=1024))
    """MCTS iterations per round, whose leaves run in parallel (a setting, not the
    worker count, so every machine gets the same program for a seed)."""
    leading_hole: bool = field(default=False, metadata=at("mcts", "bool"))
    """Eq. 5's ``??C`` before each loop; off: loops start their block, as in the
    paper's sketches (docs/synthesis.md)."""
    widening: float = field(default=0.0, metadata=at("mcts", "number", lo=0, hi=1))
    """PBR_Sket's progressive widening exponent: a sketch node with N visits has at
    most ceil(N ** widening) children; 0: all children first, as in §4.2."""
    noop_keeps_merges: bool = field(default=True, metadata=at("search", "bool"))
    """ACTION-NOOP spares a fresh action that IF-MERGE may merge (docs/synthesis.md)."""
    restart_candidates: int = field(default=0, metadata=at("restarts", "int", "candidates", lo=0, hi=10**10))
    """Restart an unsolved search from other training seeds after this many candidates,
    then after ``restart_growth`` times as many each time (or by ``restart_schedule``),
    within the time budget (0: one search; see
    :func:`~pbrlang.synth.driver.run_attempts`)."""
    restart_growth: float = field(default=2.0, metadata=at("restarts", "number", "growth", lo=1, hi=100))
    """The factor by which each restart's candidate budget grows (1: equal attempts, for
    a step whose search either finishes quickly or stalls, whatever the training seeds)."""
    restart_schedule: str = field(default="geometric",
                                  metadata=at("restarts", "choice", "schedule", choices=("geometric", "luby")))
    """``geometric``: attempt k gets ``restart_growth ** k`` times ``restart_candidates``;
    ``luby``: ``luby(k + 1)`` times (1, 1, 2, 1, 1, 2, 4, ...), for a step whose draws of
    training seeds solve it in widely different numbers of candidates (see
    :func:`~pbrlang.synth.driver.attempt_limit`)."""
    parallel_restarts: bool | None = field(default=None, metadata=at("restarts", "bool", "parallel"))
    """Run the restart attempts side by side, one per worker (each attempt's search
    serial), instead of one after another with the workers sharing each search; unset:
    for equal attempts (``restart_growth = 1``) and Luby's (see
    :func:`~pbrlang.synth.driver.parallel_restarts`).  The program is the same."""
    return_merge: bool = field(default=False, metadata=at("search", "bool"))
    """IF-MERGE may rejoin a solved branch at a later ``return`` (an extension; see
    :attr:`~pbrlang.synth.complete.SearchConfig.return_merge`)."""
    plain_pass: bool = field(default=False, metadata=at("search", "bool"))
    """Move on from a seed the best program's plain run solves even where REDUCE adds a
    conditional (an extension; see :attr:`~pbrlang.synth.complete.SearchConfig.plain_pass`)."""
    mcts_backup: str = field(default="mean", metadata=at("mcts", "choice", "backup", choices=("mean", "max")))
    """PBR_Sket's R_u in UCT: ``mean`` of the q backed up through a node (§4.2) or
    their ``max`` (an extension, for sparse rewards)."""
    prune_start_loops: bool = field(default=False, metadata=at("mcts", "bool"))
    """PBR_Sket leaves out a loop that would open the program when its condition holds
    in no training start (an extension; off: as in §4.2)."""
    mcts_stall: float = field(default=1.0, metadata=at("mcts", "number", "stall", lo=0, hi=1, above=True))
    """PBR_Sket's stall discount gamma (an extension; 1: off, as in §4.2): a leaf whose
    q has not risen for k simulations in a row backs up ``q * gamma**k``."""
    out_dir: str = field(default="out", metadata=at("output", "text", "dir"))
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
NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]{0,99}")
"""A task's name: it names its output files, so no path separators, dots or spaces."""


def _split_call(spec: str) -> tuple[str, tuple[str, ...] | None]:
    m = _CALL.match(spec)
    if not m:
        raise ValueError(spec)
    name, args = m.group(1), m.group(2)
    if args is None:
        return name, None
    return name, tuple(a.strip() for a in args.split(",") if a.strip())


def _keys() -> dict[str, Key]:
    return {f.name: dataclasses.replace(f.metadata["key"], name=f.metadata["key"].name or f.name)
            for f in fields(Task) if "key" in f.metadata}


KEYS = _keys()
"""Task attribute -> its key in a task file."""
_BY_PLACE = {(k.table, k.name): attr for attr, k in KEYS.items()}
TABLES = ("search", "mcts", "restarts", "validation", "output")


def dotted(key: Key) -> str:
    """How a message names a key: ``search.lambda`` (TOML's own spelling of it)."""
    return f"{key.table}.{key.name}" if key.table else key.name


def _num(x: float) -> str:
    return f"{x:_}" if isinstance(x, int) else f"{x:g}"


def allowed(key: Key) -> str:
    """What ``key`` may hold, as a message says it."""
    if key.kind == "int":
        return f"an integer from {_num(key.lo)} to {_num(key.hi)}"
    if key.kind == "number":
        return f"a number in {'(' if key.above else '['}{_num(key.lo)}, {_num(key.hi)}]"
    return {
        "text": "a non-empty string",
        "name": "a plain name (letters, digits, '_' and '-'; at most 100)",
        "bool": "true or false",
        "choice": " or ".join(f'"{c}"' for c in key.choices),
        "table": "a table of env args",
        "calls": f"a {'non-empty ' if key.lo else ''}list of names or calls like present(marker)",
        "names": "a list of procedure names",
        "ids": "a list of domain ids",
        "files": "a non-empty list of task files",
    }[key.kind]


def problem(key: Key, value: Any) -> str | None:
    """Why ``value`` cannot be ``key``'s (``"must be ..."``), or None when it can."""
    bad = f"must be {allowed(key)}, not {_shown(value)}"
    k = key.kind
    if k == "bool":
        return None if isinstance(value, bool) else bad
    if isinstance(value, bool):
        return bad
    if k in ("int", "number"):
        if not isinstance(value, int if k == "int" else (int, float)):
            return bad
        if isinstance(value, float) and not math.isfinite(value):
            return bad
        if value < key.lo or value > key.hi or (key.above and value == key.lo):
            return bad
        return None
    if k in ("text", "name", "choice"):
        if not isinstance(value, str) or not value:
            return bad
        if k == "name" and not NAME.fullmatch(value) or k == "choice" and value not in key.choices:
            return bad
        return None
    if k == "table":
        return None if isinstance(value, dict) else bad
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
        return bad
    if key.lo and not value:
        return bad
    if k == "calls":
        for v in value:
            try:
                _split_call(v)
            except ValueError:
                return f"must be {allowed(key)}: {v!r} is neither"
    if k == "names" and not all(v.isidentifier() for v in value):
        return bad
    return None


def _shown(value: Any) -> str:
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 200:
        try:
            return f"an integer of {len(str(abs(value)))} digits"
        except ValueError:  # more digits than Python converts
            return "an integer of over 4300 digits"
    text = repr(value) if not isinstance(value, float) or math.isfinite(value) else str(value)
    text = text if len(text) <= 60 else text[:57] + "..."
    return text if isinstance(value, (int, float)) and not isinstance(value, bool) else f"{type(value).__name__} {text}"


def _value(key: Key, value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


Where = tuple[str, ...]
"""A key's place in a file: ``("search", "lambda")``, ``("validation", "env_args", "size")``."""
Fail = Callable[[Where, str, "str | None"], NoReturn]


def locate(source: str, where: Where) -> tuple[int | None, int | None]:
    """Line and column of the key at ``where`` in TOML ``source`` (or of the nearest enclosing
    key or table header); ``(None, None)`` if the file does not spell it."""
    best: tuple[int, int, int] | None = None  # (matched length, line, column)
    table: Where = ()
    for n, line in enumerate(source.splitlines(), 1):
        header = re.match(r"\s*\[\s*([^\[\]]+?)\s*\]\s*(#.*)?$", line)
        if header:
            table = tuple(p.strip().strip("\"'") for p in header.group(1).split("."))
            spots = [(table, line.index("[") + 1)]
        else:
            m = re.match(r"(\s*)([A-Za-z0-9_\-.\"' ]+?)\s*=", line)
            if not m:
                continue
            spots = [(table + tuple(p.strip().strip("\"'") for p in m.group(2).split(".")), len(m.group(1)) + 1)]
            rest = line[m.end():]
            for inner in re.finditer(r"([A-Za-z0-9_\-]+)\s*=", rest):  # an inline table's keys
                spots.append((spots[0][0] + (inner.group(1),), m.end() + inner.start() + 1))
        for path, col in spots:
            if path == where[:len(path)] and (best is None or len(path) > best[0]):
                best = (len(path), n, col)
    return (best[1], best[2]) if best else (None, None)


def _in_file(path: str, source: str) -> Fail:
    def fail(where: Where, message: str, hint: str | None = None) -> NoReturn:
        line, col = locate(source, where) if where else (None, None)
        if line is None and where:
            line, col = locate(source, ("preset",))  # a value the preset gave
        raise PbrError(Diagnostic(message, path, line, col, source, hint))
    return fail


def load_task(path: str | Path) -> Task:
    """Read and validate a task file (names against the domain are checked by :func:`check_task`)."""
    path = str(path)
    source = _read(path, "task file")
    fail = _in_file(path, source)
    raw = _toml(path, source)
    preset = raw.pop("preset", None)
    if preset is not None:
        if not isinstance(preset, str) or preset not in PRESETS:
            fail(("preset",), f"unknown preset {_shown(preset)}", f"presets: {', '.join(PRESETS)}")
        raw = merge(PRESETS[preset], raw)
    values: dict[str, Any] = {}
    for name, value in raw.items():
        if name in TABLES:
            if not isinstance(value, dict):
                fail((name,), f"'{name}' must be a table ([{name}])", _table_hint(name))
            for sub, v in value.items():
                values[_attr(name, sub, fail)] = v
        else:
            values[_attr("", name, fail)] = value
    for attr, value in values.items():
        key = KEYS[attr]
        why = problem(key, value)
        if why is not None:
            fail(_where(key), f"'{dotted(key)}' {why}")
        values[attr] = _value(key, value)
    if "env" not in values:
        fail((), "missing key 'env' (the domain id, e.g. env = \"karel-harvester\")")
    if "name" not in values:
        values["name"] = Path(path).stem
        if not NAME.fullmatch(values["name"]):
            fail((), f"the file's name {values['name']!r} cannot name the outputs: give the task a name",
                 f"name must be {allowed(KEYS['name'])}")
    task = Task(path=path, **values)
    validate(task, fail)
    return task


MAX_BYTES = 1 << 20
"""The largest task or curriculum file read (a task file is a few hundred bytes)."""


def _read(path: str, what: str) -> str:
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_BYTES + 1)
        if len(data) > MAX_BYTES:
            raise PbrError(Diagnostic(f"not a {what}: larger than {MAX_BYTES >> 20} MiB", path))
        return data.decode("utf-8")
    except FileNotFoundError:
        raise PbrError(Diagnostic(f"no such {what}", path)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise PbrError(Diagnostic(f"cannot read {what}: {e}", path)) from None


def read_toml(path: str | Path, what: str = "task file") -> dict[str, Any]:
    """The TOML table in ``path``: read at most :data:`MAX_BYTES`, a syntax error positioned."""
    return _toml(str(path), _read(str(path), what))


def _toml(path: str, source: str) -> dict[str, Any]:
    try:
        return tomllib.loads(source)
    except ValueError as e:  # a TOMLDecodeError, or an integer of more digits than Python converts
        m = re.search(r"line (\d+), column (\d+)", str(e))
        line, col = (int(m.group(1)), int(m.group(2))) if m else (None, None)
        raise PbrError(Diagnostic(f"TOML syntax error: {str(e).split(' (at')[0]}", path, line, col, source)) from None


def _attr(table: str, name: str, fail: Fail) -> str:
    """The Task attribute the key ``name`` of ``table`` sets; a misplaced or unknown key fails."""
    attr = _BY_PLACE.get((table, name))
    if attr is not None:
        return attr
    where = (table, name) if table else (name,)
    home = [a for a, k in KEYS.items() if k.name == name or a == name or (name == "lambda" and a == "lam")]
    if home:
        key = KEYS[home[0]]
        place = f"in [{key.table}]" if key.table else "at the top of the file, before any table"
        renamed = f" as '{key.name}'" if key.name != name else ""
        fail(where, f"'{name}' belongs {place}{renamed}", _table_hint(key.table))
    close = difflib.get_close_matches(name, [dotted(k) for k in KEYS.values()] + [k.name for k in KEYS.values()], 1)
    mean = ""
    if close:
        key = next(k for k in KEYS.values() if close[0] in (k.name, dotted(k)))
        mean = f"did you mean '{dotted(key)}'? "
    here = f"[{table}]" if table else "the top of the file"
    fail(where, f"unknown key '{name}' in {here}", mean + _table_hint(table))


def _table_hint(table: str) -> str:
    keys = ", ".join(sorted(k.name for k in KEYS.values() if k.table == table))
    if table:
        return f"allowed keys in [{table}]: {keys}"
    return f"allowed keys at the top: preset, {keys}; tables: " + ", ".join(f"[{t}]" for t in TABLES)


def _where(key: Key) -> Where:
    return (key.table, key.name) if key.table else (key.name,)


def validate(task: Task, fail: Fail) -> None:
    """What no single key shows: the domains exist and accept every env-arg table, and
    the action space is not empty."""
    try:
        make(task.env, **task.env_args)
    except UnknownDomain:
        close = difflib.get_close_matches(task.env, [s.id for s in registered()], 3)
        fail(("env",), f"unknown domain {task.env!r}",
             (f"did you mean {', '.join(close)}? " if close else "") + "see `pbrlang envs`")
    except Exception as e:  # noqa: BLE001 - whatever the domain's constructor rejects them with
        _bad_args(task.env, task.env_args, ("env_args",), e, fail)
    if task.validation_env_args:
        try:
            make(task.env, **{**task.env_args, **task.validation_env_args})
        except Exception as e:  # noqa: BLE001
            _bad_args(task.env, task.validation_env_args, ("validation", "env_args"), e, fail)
    for env in task.validation_envs:
        try:
            make(env)
        except UnknownDomain:
            fail(("validation", "envs"), f"unknown domain {env!r} in 'validation.envs'", "see `pbrlang envs`")
    if task.actions is not None and set(task.actions) <= {"return"} and not task.procedures:
        fail(("actions",), "'actions' has no action but return: a program could do nothing",
             "name a skill, e.g. actions = [\"move\", \"return\"]")


def _bad_args(env: str, args: dict[str, Any], where: Where, e: Exception, fail: Fail) -> NoReturn:
    if not isinstance(e, (BadEnvArg, TypeError, ValueError, AssertionError, OverflowError, MemoryError)):
        raise e
    named = [k for k in args if re.search(rf"\b{re.escape(str(k))}\b", str(e))] or list(args)[:len(args) == 1]
    detail = str(e) or f"{env} cannot be built with them ({type(e).__name__})"
    fail(where + tuple(named[:1]), f"bad env args {args} for {env}: {detail}",
         f"see `pbrlang envs --show {env}`")


def override(task: Task, source: str, **changes: Any) -> Task:
    """``task`` with ``changes`` (Task attributes; None: unchanged) checked as the task
    file's keys are, e.g. ``override(task, "--eval-seeds", eval_seeds=0)``: a bad value is
    a :class:`PbrError` that names ``source``."""
    def fail(where: Where, message: str, hint: str | None = None) -> NoReturn:
        if where:
            message = re.sub(r"^(bad env args|unknown domain|'actions')", rf"{source}: \1", message)
        raise PbrError(Diagnostic(message, "command line", hint=hint))

    changes = {k: v for k, v in changes.items() if v is not None}
    for attr, value in changes.items():
        why = problem(KEYS[attr], value)
        if why is not None:
            fail((), f"{source} {why}")
        changes[attr] = _value(KEYS[attr], value)
    task = dataclasses.replace(task, **changes)
    validate(task, fail)
    return task


def check_task(task: Task, sig: Signature) -> None:
    """Every predicate and action the task names must exist in the domain, with the right
    objects; every validation domain must share the domain's own signature (``sig`` may
    add library procedures)."""
    source = Path(task.path).read_text(encoding="utf-8") if task.path and Path(task.path).is_file() else ""
    fail = _in_file(task.path, source)
    own = make(task.env).signature if task.validation_envs else None
    for env in task.validation_envs:
        try:
            other = make(env)
        except UnknownDomain:
            fail(("validation", "envs"), f"unknown domain {env!r} in 'validation.envs'", "see `pbrlang envs`")
        if other.signature != own:
            fail(("validation", "envs"), f"{env!r} in 'validation.envs' has another signature than {task.env}")
    ground_p = sig.ground_predicates()
    for spec in task.predicates or ():
        name, args = _split_call(spec)
        if not any(n == name and (args is None or a == args) for n, a in ground_p):
            names = ", ".join(sorted({n for n, _ in ground_p}))
            fail(("predicates",), f"unknown predicate {spec!r} for {task.env}", f"allowed: {names}")
    ground_s = sig.ground_skills()
    for spec in task.actions or ():
        name, args = _split_call(spec)
        if name == "return" and not args:
            continue
        if not any(n == name and (args is None or a == args) for n, a in ground_s):
            names = ", ".join(sorted({n for n, _ in ground_s} | {"return"}))
            fail(("actions",), f"unknown action {spec!r} for {task.env}", f"allowed: {names}")

def episode_budget(task: Task) -> Budget:
    """The budget every episode of the task's search and evaluation runs under."""
    return Budget(horizon=task.horizon, sim_steps=task.sim_steps, seconds=task.episode_seconds)


def with_overrides(task: Task, **changes: Any) -> Task:
    """``task`` with ``changes`` (None: unchanged), unchecked: for settings the code itself
    chooses (command-line values go through :func:`override`)."""
    return dataclasses.replace(task, **{k: v for k, v in changes.items() if v is not None})


_CURRICULUM = {"curriculum": Key("", "curriculum", "files", lo=1), "library": Key("", "library", "text"),
               "verify_seeds": Key("", "verify_seeds", "int", lo=1, hi=1_000_000),
               "repair": Key("", "repair", "bool")}


def read_curriculum(path: str | Path) -> tuple[tuple[Path, ...], Path, int, bool]:
    """A curriculum file's task files (each loaded and checked here, so a bad step is
    reported before the first one runs), library directory, ``verify_seeds`` and
    ``repair``."""
    path = Path(path)
    source = _read(str(path), "curriculum file")
    fail = _in_file(str(path), source)
    raw = _toml(str(path), source)
    for name, value in raw.items():
        key = _CURRICULUM.get(name)
        if key is None:
            fail((name,), f"unknown key {name!r} in a curriculum file", "allowed keys: " + ", ".join(_CURRICULUM))
        why = problem(key, value)
        if why is not None:
            fail((name,), f"'{name}' {why}")
    steps = raw.get("curriculum")
    if steps is None:
        fail((), "missing key 'curriculum' (the task files in order)")

    def near(p: str) -> Path:  # relative to the curriculum file, without "a/../"
        return Path(os.path.normpath(path.parent / p))

    files = tuple(near(t) for t in steps)
    seen: dict[str, Path] = {}
    for file in files:
        if not file.is_file():
            fail(("curriculum",), f"no such task file {str(file)!r} in 'curriculum'")
        if "curriculum" in read_toml(file):
            fail(("curriculum",), f"{str(file)!r} in 'curriculum' is a curriculum, not a task file")
        proc = re.sub(r"\W", "_", load_task(file).name)
        if proc in seen:
            fail(("curriculum",), f"{str(seen[proc])!r} and {str(file)!r} both name the library procedure {proc!r}",
                 "give one of them another name")
        seen[proc] = file
    return files, near(raw.get("library", "lib")), raw.get("verify_seeds", 100), raw.get("repair", False)
