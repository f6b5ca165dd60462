"""Load a program with its imports, resolved only inside a library directory.

``import "doorkey";`` in a program reads ``<library>/doorkey.pbr`` and brings in
its procedures (and, transitively, theirs).  The library directory is given by
the caller (``--lib``); by default it is the program's own directory.  A path
that is absolute or leaves the library directory (``..``, a symlink out) is an
error at the import.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pbrlang.lang import ast as A
from pbrlang.lang.errors import PbrError, error_at
from pbrlang.lang.parser import parse, read_source


@dataclass(frozen=True)
class Loaded:
    """A parsed program, its source, and the procedures its imports bring in."""

    program: A.Program
    source: str
    file: str
    imported: tuple[A.ProcDef, ...] = ()

    def linked(self) -> A.Program:
        """The program with imported procedures added (what the interpreter runs)."""
        import dataclasses

        return dataclasses.replace(self.program, procedures=self.imported + self.program.procedures)


def resolve_import(path: str, library: Path) -> Path:
    """The file an import names, or ``ValueError`` saying why it is not allowed."""
    if not path:
        raise ValueError("empty import path")
    p = Path(path)
    if p.is_absolute():
        raise ValueError("imports are relative to the library directory; absolute paths are not allowed")
    if p.suffix != ".pbr":
        p = p.with_name(p.name + ".pbr")
    root = library.resolve()
    target = (root / p).resolve()
    if not target.is_relative_to(root):
        raise ValueError(f"import {path!r} leaves the library directory {library}")
    return target


def load(file: str | Path, library: str | Path | None = None) -> Loaded:
    """Parse ``file`` and resolve its imports inside ``library``."""
    file = Path(file)
    source = read_source(file)
    program = parse(source, str(file))
    lib = Path(library) if library is not None else file.resolve().parent
    return Loaded(program, source, str(file), _imports(program, source, str(file), lib, [file.resolve()]))


def _imports(program: A.Program, source: str, file: str, lib: Path, chain: list[Path]) -> tuple[A.ProcDef, ...]:
    out: list[A.ProcDef] = []
    seen: set[str] = set()
    for imp in program.imports:
        try:
            target = resolve_import(imp.path, lib)
        except ValueError as e:
            raise PbrError(error_at(str(e), file, source, imp.span)) from None
        if target in chain:
            cycle = " -> ".join(p.name for p in chain[chain.index(target):] + [target])
            raise PbrError(error_at(f"import cycle: {cycle}", file, source, imp.span))
        if not target.is_file():
            raise PbrError(error_at(f"no library file {imp.path!r} in {lib}", file, source, imp.span))
        sub_source = read_source(target)
        sub = parse(sub_source, str(target))
        if sub.body:
            first = sub.body[0]
            raise PbrError(
                error_at(
                    "a library file holds procedures only (def ...), not statements",
                    str(target),
                    sub_source,
                    first.span,
                )
            )
        for proc in _imports(sub, sub_source, str(target), lib, chain + [target]) + sub.procedures:
            if proc.name not in seen:
                seen.add(proc.name)
                out.append(proc)
    return tuple(out)
