"""A seeded, count-bounded fuzzer of the language pipeline: parse -> check -> fmt -> parse -> run.

Each case mutates one program of ``programs/`` or ``tests/data/`` (characters,
tokens, odd unicode and control characters, injected comments, line ends, deep
nesting) and pushes it through the pipeline.  A case may be rejected with a
:class:`PbrError`; anything else escaping is an internal error.  What parses
must format to text that parses back to the same AST, formats to itself, and,
on the program's Karel domain, earns the same rewards.  Used by
``tests/test_fuzz.py`` (a small run) and ``benchmarks/fuzz.py`` (a large one).
"""

from __future__ import annotations

import random
import re
import traceback
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from pbrlang.lang import ast as A
from pbrlang.lang.check import check
from pbrlang.lang.errors import PbrError
from pbrlang.lang.parser import MAX_NESTING, parse
from pbrlang.lang.printer import print_program

ROOT = Path(__file__).resolve().parents[1]
KAREL = ("cleanhouse", "doorkey", "fourcorners", "harvester", "maze", "stairclimber", "topoff")

ODD = ["\x00", "\r", "\v", "\f", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029", "\ufeff", "\u200b", "é",
       "\U0001f916", "\t", "\x7f", "\\", '"', "`"]
PUNCT = list(";{}()!&?@/*,:\n ") + ["//", "/*", "*/", "??", "??C", "??S1", "??c"]
WORDS = ["while", "if", "else", "not", "and", "or", "def", "import", "return", "skip", "true", "type",
         "predicate", "skill", "@pre", "@post", "move", "turnLeft", "frontIsClear", "present", "marker", "x"]
TOKEN = re.compile(r"//[^\n]*|/\*.*?\*/|\s+|[A-Za-z_][A-Za-z0-9_]*|\?\?_?[SCc][0-9]*|@\w+|.", re.S)


def corpus() -> list[Path]:
    """Every program the repository ships, in a fixed order."""
    return sorted(p for d in ("programs", "tests/data") for p in (ROOT / d).rglob("*.pbr"))


def domain_id(path: Path) -> str | None:
    """The Karel domain a corpus file is written for, if any."""
    name = path.stem.lower()
    return next((f"karel-{k}" for k in KAREL if k in name), None)


# ----- mutations -----------------------------------------------------------------


def _pos(rng: random.Random, s: str) -> int:
    return rng.randrange(len(s) + 1)


def _char(rng: random.Random, s: str) -> str:
    i = _pos(rng, s)
    op = rng.choice(["insert", "delete", "duplicate", "swap"])
    if op == "insert":
        return s[:i] + rng.choice(ODD + PUNCT) + s[i:]
    if op == "delete":
        return s[:i] + s[i + 1 :]
    if op == "duplicate":
        j = min(len(s), i + rng.randint(1, 12))
        return s[:j] + s[i:j] + s[j:]
    j = _pos(rng, s)
    if i > j:
        i, j = j, i
    if j >= len(s) or i == j:
        return s
    return s[:i] + s[j] + s[i + 1 : j] + s[i] + s[j + 1 :]


def _token(rng: random.Random, s: str) -> str:
    toks = TOKEN.findall(s)
    if not toks:
        return s
    i = rng.randrange(len(toks))
    op = rng.choice(["insert", "delete", "duplicate", "swap"])
    if op == "insert":
        toks.insert(i, rng.choice(WORDS + PUNCT) + rng.choice(["", " "]))
    elif op == "delete":
        del toks[i]
    elif op == "duplicate":
        j = min(len(toks), i + rng.randint(1, 8))
        toks[j:j] = toks[i:j]
    else:
        j = rng.randrange(len(toks))
        toks[i], toks[j] = toks[j], toks[i]
    return "".join(toks)


def _comment(rng: random.Random, s: str) -> str:
    text = "".join(rng.choice(ODD + ["a", " ", "move();", "}", "*", "/"]) for _ in range(rng.randint(0, 6)))
    c = rng.choice([f"// {text}", f"/* {text} */", f"/*{text}\n{text}*/", "//", "/**/"])
    lines = s.split("\n")
    i = rng.randrange(len(lines))
    line = lines[i]
    if rng.random() < 0.5:
        lines[i] = line + " " + c  # at the end of a line
    else:
        k = rng.randint(0, len(line))
        lines[i] = line[:k] + c + ("\n" if c.startswith("//") else "") + line[k:]
    return "\n".join(lines)


def _line_ends(rng: random.Random, s: str) -> str:
    op = rng.choice(["crlf", "bom", "cr", "no-final-newline"])
    if op == "crlf":
        return s.replace("\n", "\r\n")
    if op == "bom":
        return "\ufeff" + s
    if op == "cr":
        return s.replace("\n", "\r")
    return s.rstrip("\n")


def _deep(rng: random.Random, s: str) -> str:
    n = rng.choice([MAX_NESTING - 1, MAX_NESTING, MAX_NESTING + 1, rng.randint(1, 30)])
    kind = rng.choice(["while", "if", "else-if", "not", "block"])
    if kind == "while":
        return "while (frontIsClear()) {\n" * n + s + "}\n" * n
    if kind == "if":
        return "if (frontIsClear()) {\n" * n + s + "}\n" * n
    if kind == "else-if":
        return "if (frontIsClear()) { move(); }" + " else if (not frontIsClear()) { turnLeft(); }" * n + "\n" + s
    if kind == "not":
        return "while (" + "not " * n + "frontIsClear()) { move(); }\n" + s
    return "{" * n + s + "}" * n


MUTATIONS = {"char": _char, "token": _token, "comment": _comment, "line-ends": _line_ends, "deep": _deep}


def mutate(rng: random.Random, source: str) -> tuple[str, list[str]]:
    """``source`` with one to three mutations applied, and their names."""
    names = [rng.choice(list(MUTATIONS)) for _ in range(rng.randint(1, 3))]
    for name in names:
        source = MUTATIONS[name](rng, source)
    return source, names


# ----- the pipeline ----------------------------------------------------------------


@dataclass
class Report:
    """Counts of what the cases reached, and every failure with a way to reproduce it."""

    counts: Counter = field(default_factory=Counter)
    failures: list[str] = field(default_factory=list)
    rejected_sources: list[tuple[str, str]] = field(default_factory=list)  # (name, source) with syntax errors

    def fail(self, what: str, name: str, source: str) -> None:
        self.failures.append(f"{name}: {what}\n--- source ---\n{source[:2000]!r}")


class Runner:
    """Runs cases; domains are made once and reused."""

    def __init__(self, seeds: tuple[int, ...] = (0, 1), horizon: int = 30, keep_rejected: int = 0):
        self.seeds, self.horizon, self.keep_rejected = seeds, horizon, keep_rejected
        self.domains: dict[str, object] = {}
        self.report = Report()

    def domain(self, env: str):
        if env not in self.domains:
            from pbrlang.domains.base import make

            self.domains[env] = make(env)
        return self.domains[env]

    def rewards(self, prog: A.Program, env: str) -> list[tuple]:
        from pbrlang.runtime.evaluate import SerialEvaluator
        from pbrlang.runtime.outcome import Budget

        ev = SerialEvaluator().evaluate(prog, self.domain(env), list(self.seeds), Budget(horizon=self.horizon))
        return [(e.reward, e.steps, e.status) for e in ev.episodes]

    def case(self, name: str, source: str, env: str | None) -> None:
        c, r = self.report.counts, self.report
        c["cases"] += 1
        try:
            prog = parse(source, name)
        except PbrError:
            c["rejected"] += 1
            if len(r.rejected_sources) < self.keep_rejected:
                r.rejected_sources.append((name, source))
            return
        except Exception:
            return r.fail(f"parse: internal error\n{traceback.format_exc(limit=-3)}", name, source)
        c["parsed"] += 1
        try:
            text = print_program(prog)
            again = parse(text, name + " (formatted)")
        except Exception:
            return r.fail(f"fmt: formatted text does not parse\n{traceback.format_exc(limit=-3)}", name, source)
        if again != prog:
            return r.fail(f"fmt changed the program\n--- formatted ---\n{text[:2000]}", name, source)
        if print_program(again) != text:
            return r.fail("fmt is not idempotent", name, source)
        c["formatted"] += 1
        domain = self.domain(env) if env else None
        try:
            check(prog, domain.signature if domain else None, file=name, source=source)
        except PbrError:
            c["check-rejected"] += 1
            return
        except Exception:
            return r.fail(f"check: internal error\n{traceback.format_exc(limit=-3)}", name, source)
        c["checked"] += 1
        if env is None or prog.imports:
            return
        try:
            before, after = self.rewards(prog, env), self.rewards(again, env)
        except Exception:
            return r.fail(f"run: internal error\n{traceback.format_exc(limit=-3)}", name, source)
        if before != after:
            return r.fail(f"formatted program earns different rewards: {before} != {after}", name, source)
        c["run"] += 1


def fuzz(cases: int, seed: int = 0, keep_rejected: int = 0) -> Report:
    """Run ``cases`` mutated programs, the same ones for the same ``seed``."""
    files = corpus()
    texts = [(p, p.read_text(encoding="utf-8")) for p in files]
    runner = Runner(keep_rejected=keep_rejected)
    for i in range(cases):
        rng = random.Random(f"{seed}:{i}")
        path, text = texts[i % len(texts)]
        source, names = (text, ["none"]) if i < len(texts) else mutate(rng, text)  # each file as it is, first
        runner.case(f"{path.relative_to(ROOT)}#{seed}:{i}[{'+'.join(names)}]", source, domain_id(path))
    return runner.report
