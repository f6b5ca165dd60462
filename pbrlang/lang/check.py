"""Static checks of a program against a DSL signature, each error with its position.

Checked: unknown predicate, skill, procedure or object; wrong number of
arguments; an object of the wrong type; declarations that disagree with the
domain; duplicate procedures; and, with or without a signature, names that are
keywords and duplicate parameters (the grammar accepts both, but such a
procedure could never be called or compiled).  Holes are allowed (partial
programs are programs).
"""

from __future__ import annotations

import difflib

from pbrlang.lang import ast as A
from pbrlang.lang.errors import Diagnostic, PbrError, error_at
from pbrlang.lang.signature import PredicateSig, Signature, SkillSig


def declared_signature(program: A.Program) -> Signature:
    """The signature a program declares for itself (``type``/``predicate``/``skill``)."""
    return Signature(
        tuple((t.name, t.objects) for t in program.types),
        tuple(PredicateSig(p.name, p.params) for p in program.predicates),
        tuple(SkillSig(s.name, s.params) for s in program.skills),
    )


KEYWORDS = frozenset(
    {"and", "def", "else", "if", "import", "not", "or", "predicate", "return", "skill", "skip", "true", "type", "while"}
)
"""The grammar's keywords: no procedure, parameter, type, object, predicate or skill may be named so."""


def structure_errors(program: A.Program, file: str, source: str | None) -> list[Diagnostic]:
    """Names that are keywords and duplicate parameters, each at its position."""
    errors: list[Diagnostic] = []

    def keyword(what: str, name: str, node) -> None:
        if name in KEYWORDS:
            article = "an" if what[0] in "aeiou" else "a"
            errors.append(error_at(f"{name!r} is a keyword and cannot name {article} {what}", file, source,
                                   node.span, f"rename it, e.g. {name}_"))

    for t in program.types:
        keyword("type", t.name, t)
        for o in t.objects:
            keyword("object", o, t)
    for d in program.predicates:
        keyword("predicate", d.name, d)
    for d in program.skills:
        keyword("skill", d.name, d)
    for p in program.procedures:
        keyword("procedure", p.name, p)
        seen: set[str] = set()
        for prm in p.params:
            keyword("parameter", prm.name, prm)
            if prm.name in seen:
                errors.append(error_at(f"parameter {prm.name!r} appears twice in {p.name!r}", file, source, prm.span))
            seen.add(prm.name)
    return errors


def _suggest(name: str, options) -> str | None:
    close = difflib.get_close_matches(name, list(options), n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}?" if close else None


class _Checker:
    def __init__(self, sig: Signature, procedures: dict[str, A.ProcDef], file: str, source: str | None):
        self.sig, self.procs, self.file, self.source = sig, procedures, file, source
        self.errors: list[Diagnostic] = []

    def err(self, msg: str, node, hint: str | None = None) -> None:
        self.errors.append(error_at(msg, self.file, self.source, node.span, hint))

    def args(self, what: str, node, params: tuple[str, ...], args: tuple[str, ...], scope: dict[str, str | None]):
        if len(args) != len(params):
            want = f"{len(params)} argument{'s' * (len(params) != 1)}"
            sig = f"{node.name}({', '.join(params)})"
            self.err(f"{what} {node.name!r} takes {want}, got {len(args)}", node, f"signature: {sig}")
            return
        for arg, ptype in zip(args, params):
            if arg in scope:
                atype = scope[arg]
                if atype is not None and ptype is not None and atype != ptype:
                    self.err(f"parameter {arg!r} has type {atype}, but {node.name!r} needs {ptype}", node)
                continue
            otype = self.sig.type_of(arg)
            if otype is None:
                objects = [o for _, objs in self.sig.types for o in objs] + list(scope)
                self.err(f"unknown object {arg!r}", node, _suggest(arg, objects))
            elif ptype is not None and otype != ptype:
                allowed = ", ".join(self.sig.objects_of(ptype)) if any(t == ptype for t, _ in self.sig.types) else ""
                self.err(
                    f"{arg!r} is a {otype}, but {node.name!r} needs a {ptype}",
                    node,
                    f"{ptype} objects: {allowed}" if allowed else None,
                )

    def pred(self, p: A.Pred, scope) -> None:
        ps = self.sig.predicate(p.name)
        if ps is None:
            self.err(f"unknown predicate {p.name!r}", p, _suggest(p.name, [x.name for x in self.sig.predicates]))
            return
        self.args("predicate", p, ps.params, p.args, scope)

    def call(self, c: A.Call, scope) -> None:
        sk = self.sig.skill(c.name)
        if sk is not None:
            self.args("skill", c, sk.params, c.args, scope)
            return
        proc = self.procs.get(c.name)
        if proc is not None:
            self.args("procedure", c, tuple(p.type for p in proc.params), c.args, scope)
            return
        if self.sig.predicate(c.name) is not None:
            self.err(f"{c.name!r} is a predicate, not a skill", c, "predicates go in conditions: if (...) / while (...)")
            return
        names = [s.name for s in self.sig.skills] + list(self.procs)
        self.err(f"unknown skill or procedure {c.name!r}", c, _suggest(c.name, names))

    def stmts(self, stmts: tuple[A.Stmt, ...], scope) -> None:
        for s in A.walk(stmts):
            for conj in (s.pre, s.post):
                if conj is not None:
                    for lit in conj.literals:
                        self.pred(lit.pred, scope)
            if isinstance(s, A.Call):
                self.call(s, scope)
            elif isinstance(s, (A.While, A.If)):
                for p in A.walk_cond(s.cond):
                    self.pred(p, scope)


def _check_declarations(program: A.Program, domain: Signature, c: _Checker) -> None:
    for t in program.types:
        if not any(name == t.name for name, _ in domain.types):
            c.err(f"type {t.name!r} is not in the domain", t, _suggest(t.name, [n for n, _ in domain.types]))
        elif set(t.objects) - set(domain.objects_of(t.name)):
            extra = ", ".join(sorted(set(t.objects) - set(domain.objects_of(t.name))))
            c.err(f"type {t.name!r} has no object(s) {extra} in the domain", t)
    for decl, lookup, what in [(d, domain.predicate, "predicate") for d in program.predicates] + [
        (d, domain.skill, "skill") for d in program.skills
    ]:
        found = lookup(decl.name)
        if found is None:
            c.err(f"{what} {decl.name!r} is not in the domain", decl)
        elif found.params != decl.params:
            c.err(
                f"{what} {decl.name!r} is declared ({', '.join(decl.params)}) "
                f"but the domain has ({', '.join(found.params)})",
                decl,
            )


def check(
    program: A.Program,
    signature: Signature | None = None,
    *,
    imported: tuple[A.ProcDef, ...] = (),
    origins: tuple[tuple[str, str], ...] = (),
    file: str = "<input>",
    source: str | None = None,
) -> None:
    """Raise :class:`PbrError` listing every problem; return quietly if there is none.

    ``signature`` is the domain's; without one, the program's own declarations are
    used (and with neither, only procedures and their arities are checked).  Imported
    procedures are checked against ``signature`` too, where one is given (a library is
    written for a domain, not for the program's declarations); ``origins`` holds the
    file and source of each, so their errors point into the library file.
    """
    own = declared_signature(program)
    sig = signature if signature is not None else own
    procs: dict[str, A.ProcDef] = {}
    c = _Checker(sig, procs, file, source)
    c.errors.extend(structure_errors(program, file, source))
    if signature is not None:
        _check_declarations(program, signature, c)
    libs = [_Checker(sig, procs, *origin) for origin in origins]
    libs += [c] * (len(imported) - len(libs))
    for p, pc in zip(tuple(imported) + program.procedures, libs + [c] * len(program.procedures)):
        if p.name in procs:
            pc.err(f"procedure {p.name!r} is defined twice", p)
        elif sig.skill(p.name) is not None:
            pc.err(f"procedure {p.name!r} has the name of a skill", p)
        procs[p.name] = p
    permissive = signature is None and not (program.types or program.predicates or program.skills)
    if permissive:
        _check_procedure_calls(program, procs, c)
    else:
        checked = list(zip(imported, libs)) if signature is not None else []
        for p, pc in checked + [(p, c) for p in program.procedures]:
            for prm in p.params:
                if prm.type is not None and not any(t == prm.type for t, _ in sig.types):
                    pc.err(f"unknown type {prm.type!r} for parameter {prm.name!r}", prm)
            pc.stmts(p.body, {prm.name: prm.type for prm in p.params})
        c.stmts(program.body, {})
    errors = [e for lib in dict.fromkeys(libs) if lib is not c for e in lib.errors] + c.errors
    if errors:
        raise PbrError(errors)


def _check_procedure_calls(program: A.Program, procs: dict[str, A.ProcDef], c: _Checker) -> None:
    for body in [program.body] + [p.body for p in program.procedures]:
        for s in A.walk(body):
            if isinstance(s, A.Call) and s.name in procs and len(s.args) != len(procs[s.name].params):
                n = len(procs[s.name].params)
                c.err(f"procedure {s.name!r} takes {n} argument{'s' * (n != 1)}, got {len(s.args)}", s)
