"""Load a program with its imports, resolved only inside a library directory.

``import "doorkey";`` in a program reads ``<library>/doorkey.pbr`` and brings in
its procedures (and, transitively, theirs).  The library directory is given by
the caller (``--lib``); by default it is the program's own directory.  A path
that is absolute or leaves the library directory (``..``, a symlink out) is an
error at the import, and so is a path that names no file (``""``, ``"."``,
``"a/"``).  A procedure may be defined in one file only: two library files
defining the same name is an error at the second definition (a file imported
twice, e.g. by two libraries, is read once).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pbrlang.lang import ast as A
from pbrlang.lang.check import structure_errors
from pbrlang.lang.errors import PbrError, error_at
from pbrlang.lang.parser import parse
from pbrlang.lang.source import BOM, read_source


@dataclass(frozen=True)
class Loaded:
    """A parsed program, its source, and the procedures its imports bring in."""

    program: A.Program
    source: str
    file: str
    imported: tuple[A.ProcDef, ...] = ()
    origins: tuple[tuple[str, str], ...] = ()
    """The library file and source of each imported procedure, in the same order (for
    errors positioned where the procedure is written)."""

    def linked(self) -> A.Program:
        """The program with imported procedures added (what the interpreter runs)."""
        import dataclasses

        return dataclasses.replace(self.program, procedures=self.imported + self.program.procedures)


def resolve_import(path: str, library: Path) -> Path:
    """The file an import names, or ``ValueError`` saying why it is not allowed."""
    if not path:
        raise ValueError("empty import path")
    last = path.replace("\\", "/").rsplit("/", 1)[-1]
    if last in ("", ".", ".."):
        raise ValueError(f"import {path!r} names a directory, not a library file")
    p = Path(path)
    if p.is_absolute():
        raise ValueError("imports are relative to the library directory; absolute paths are not allowed")
    if p.suffix != ".pbr":
        p = p.with_name(p.name + ".pbr")
    try:
        root = library.resolve()
        target = (root / p).resolve()
    except RuntimeError:  # Python < 3.13 says a symbolic-link loop so (3.13: OSError ELOOP, below)
        raise ValueError(f"import {path!r} is a symbolic link that loops back on itself") from None
    if not target.is_relative_to(root):
        raise ValueError(f"import {path!r} leaves the library directory {library}")
    return target


def load(file: str | Path, library: str | Path | None = None) -> Loaded:
    """Parse ``file`` and resolve its imports inside ``library``."""
    file = Path(file)
    source = read_source(file).removeprefix(BOM)  # positions in errors count from after it
    program = parse(source, str(file))
    lib = Path(library) if library is not None else file.resolve().parent
    linker = _Linker(lib)
    linker.imports(program, source, str(file), [file.resolve()])
    return Loaded(program, source, str(file), tuple(linker.procedures), tuple(linker.origins))


class _Linker:
    """Reads library files once each and collects their procedures, in import order."""

    def __init__(self, lib: Path):
        self.lib = lib
        self.procedures: list[A.ProcDef] = []
        self.origins: list[tuple[str, str]] = []
        self.defined: dict[str, Path] = {}  # procedure name -> the library file defining it
        self.done: set[Path] = set()

    def imports(self, program: A.Program, source: str, file: str, chain: list[Path]) -> None:
        for imp in program.imports:
            target = self.target(imp, source, file, chain)
            if target in self.done:
                continue
            sub_source = read_source(target).removeprefix(BOM)
            sub = parse(sub_source, str(target))
            if sub.body:
                raise PbrError(error_at("a library file holds procedures only (def ...), not statements",
                                        str(target), sub_source, sub.body[0].span))
            problems = structure_errors(sub, str(target), sub_source)
            if problems:
                raise PbrError(problems)
            self.imports(sub, sub_source, str(target), chain + [target])
            self.done.add(target)
            for proc in sub.procedures:
                first = self.defined.get(proc.name)
                if first is not None:
                    raise PbrError(error_at(f"procedure {proc.name!r} is already defined in {first}",
                                            str(target), sub_source, proc.span,
                                            "a procedure may be defined in one library file only"))
                self.defined[proc.name] = target
                self.procedures.append(proc)
                self.origins.append((str(target), sub_source))

    def target(self, imp: A.Import, source: str, file: str, chain: list[Path]) -> Path:
        """The library file ``imp`` names, or a positioned error saying why there is none."""
        try:
            target = resolve_import(imp.path, self.lib)
            exists = target.is_file()
        except ValueError as e:
            raise PbrError(error_at(str(e), file, source, imp.span)) from None
        except OSError as e:
            why = f"cannot import {imp.path[:60]!r}: {e.strerror or e}"
            raise PbrError(error_at(why, file, source, imp.span)) from None
        if target in chain:
            cycle = " -> ".join(p.name for p in chain[chain.index(target):] + [target])
            raise PbrError(error_at(f"import cycle: {cycle}", file, source, imp.span))
        if not exists:
            raise PbrError(error_at(f"no library file {imp.path!r} in {self.lib}", file, source, imp.span))
        return target
