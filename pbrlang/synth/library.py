"""A library directory of procedures (§4.3) as actions of a task's DSL.

Every procedure in ``<library>/*.pbr`` becomes a skill of the task's signature,
typed by its parameters (``def skill_1(o1: Marker)`` gives ``skill_1(Marker)``),
so a task file can list ``skill_1(marker)`` among its actions; the synthesizer
runs such an action as the procedure body (:class:`~pbrlang.synth.rules.ProcedureSkill`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from pbrlang.lang import ast as A
from pbrlang.lang.errors import Diagnostic, PbrError
from pbrlang.lang.loader import resolve_import
from pbrlang.lang.parser import parse, read_source
from pbrlang.lang.signature import Signature, SkillSig
from pbrlang.synth.lift import bind
from pbrlang.synth.program import from_ast
from pbrlang.synth.rules import ProcedureSkill


@dataclass(frozen=True)
class Library:
    directory: Path
    procedures: dict[str, A.ProcDef]
    files: dict[str, str]
    """Procedure name -> the file stem to ``import``."""
    broken: dict[str, str] = dataclasses.field(default_factory=dict)
    """File stem -> the missing import that keeps its procedures out (e.g. an earlier
    curriculum step's procedure that was removed)."""

    def signature(self, base: Signature) -> Signature:
        """``base`` with every procedure added as a skill."""
        extra = tuple(SkillSig(p.name, tuple(par.type for par in p.params)) for p in self.procedures.values())
        return Signature(base.types, base.predicates, base.skills + extra)

    def skills(self, sig: Signature) -> dict[str, ProcedureSkill]:
        """Each procedure instantiated for every well-typed object tuple (``sig`` from :meth:`signature`)."""
        out = {}
        for name, proc in self.procedures.items():
            bodies = {args: from_ast(A.Program(body=bind(proc, args)), sig).body
                      for n, args in sig.ground_skills() if n == name}
            out[name] = ProcedureSkill(name, bodies)
        return out

    def callers(self, name: str) -> set[str]:
        """``name`` and every procedure that calls it, directly or through others: what a
        curriculum step synthesizing ``name`` again must not be offered (its program,
        lifted, would call itself)."""
        calls = {n: {s.name for s in A.walk(p.body) if isinstance(s, A.Call)} for n, p in self.procedures.items()}
        found, grew = {name}, True
        while grew:
            more = {n for n, called in calls.items() if called & found} - found
            found, grew = found | more, bool(more)
        return found

    def link(self, program: A.Program) -> A.Program:
        """``program`` made runnable on its own: its imports replaced by every library procedure."""
        return dataclasses.replace(program, imports=(), procedures=tuple(self.procedures.values()))

    def imports_for(self, names) -> tuple[A.Import, ...]:
        return tuple(A.Import(stem) for stem in sorted({self.files[n] for n in names if n in self.files}))


def _library_files(directory: Path) -> list[Path]:
    """The ``*.pbr`` files of ``directory``, each as an ``import`` of its stem resolves it
    (:func:`~pbrlang.lang.loader.resolve_import`): a link out of the directory is refused
    here as ``run`` refuses the import."""
    files = []
    for f in sorted(directory.glob("*.pbr")):
        try:
            resolve_import(f.name, directory)
        except ValueError as e:
            why = f"{e} (a link?): a library file must be inside it" if "leaves" in str(e) else str(e)
            raise PbrError(Diagnostic(why, str(f))) from None
        files.append(f)
    return files


def load_library(directory: str | Path, base: Signature) -> Library:
    """Read every ``*.pbr`` in ``directory``; procedures need typed parameters.  A file
    whose imports are not all there (directly or through another file) is left out and
    listed in :attr:`Library.broken`."""
    directory = Path(directory)
    if not directory.is_dir():
        raise PbrError(Diagnostic("no such library directory", str(directory)))
    parsed = {f.stem: parse(read_source(f), str(f)) for f in _library_files(directory)}
    broken: dict[str, str] = {}

    def missing(imp: A.Import) -> bool:
        """Whether the import names no file, as the loader resolves it, or a broken one."""
        try:
            target = resolve_import(imp.path, directory)
        except ValueError:
            return True
        return not target.is_file() or target.stem in broken

    changed = True
    while changed:  # until no file imports a missing or broken one
        changed = False
        for stem, prog in parsed.items():
            gone = next((i.path for i in prog.imports if missing(i)), None)
            if stem not in broken and gone is not None:
                broken[stem], changed = gone, True
    procedures: dict[str, A.ProcDef] = {}
    files: dict[str, str] = {}
    for stem, prog in parsed.items():
        if stem in broken:
            continue
        for p in prog.procedures:
            f = directory / f"{stem}.pbr"
            if any(par.type is None for par in p.params):
                raise PbrError(Diagnostic(f"library procedure {p.name!r} needs typed parameters "
                                          f"to be an action (e.g. o1: Marker)", str(f)))
            if p.name in procedures or base.skill(p.name):
                raise PbrError(Diagnostic(f"library procedure {p.name!r} is defined twice or shadows a skill", str(f)))
            procedures[p.name] = p
            files[p.name] = stem
    return Library(directory, procedures, files, broken)
