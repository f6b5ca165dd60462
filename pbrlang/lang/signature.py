"""A DSL signature: object types with their objects, predicates and skills (paper §3).

Domains publish one; the checker validates programs against it; ``pbrlang envs
--show`` prints it in ``.pbr`` declaration syntax.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator


@dataclass(frozen=True)
class PredicateSig:
    """A predicate ``name(T1, ..., Tn)``; ``params`` are object type names."""

    name: str
    params: tuple[str, ...] = ()


@dataclass(frozen=True)
class SkillSig:
    """A skill ``name(T1, ..., Tn)``; ``params`` are object type names."""

    name: str
    params: tuple[str, ...] = ()


@dataclass(frozen=True)
class Signature:
    """Object types (each with its objects), predicates and skills of a DSL."""

    types: tuple[tuple[str, tuple[str, ...]], ...] = ()
    predicates: tuple[PredicateSig, ...] = ()
    skills: tuple[SkillSig, ...] = ()

    def objects_of(self, type_name: str) -> tuple[str, ...]:
        for name, objects in self.types:
            if name == type_name:
                return objects
        raise KeyError(type_name)

    def type_of(self, obj: str) -> str | None:
        for name, objects in self.types:
            if obj in objects:
                return name
        return None

    def predicate(self, name: str) -> PredicateSig | None:
        return next((p for p in self.predicates if p.name == name), None)

    def skill(self, name: str) -> SkillSig | None:
        return next((s for s in self.skills if s.name == name), None)

    def ground_predicates(self) -> tuple[tuple[str, tuple[str, ...]], ...]:
        """Every predicate applied to every well-typed object tuple, in a fixed order.

        This order defines the bits of the abstract state alpha(sigma) (§4.1):
        bit ``i`` is the truth of ``ground_predicates()[i]``.
        """
        out: list[tuple[str, tuple[str, ...]]] = []
        for p in self.predicates:
            for args in self._ground_args(p.params):
                out.append((p.name, args))
        return tuple(out)

    def ground_skills(self) -> tuple[tuple[str, tuple[str, ...]], ...]:
        """Every skill applied to every well-typed object tuple (the action space C)."""
        return tuple((s.name, args) for s in self.skills for args in self._ground_args(s.params))

    def _ground_args(self, params: tuple[str, ...]) -> Iterator[tuple[str, ...]]:
        if not params:
            yield ()
            return
        first, rest = params[0], params[1:]
        for obj in self.objects_of(first):
            for tail in self._ground_args(rest):
                yield (obj, *tail)

    def to_source(self) -> str:
        """The signature as ``.pbr`` declarations."""
        lines = [f"type {t} {{ {', '.join(objs)} }}" for t, objs in self.types]
        lines += [f"predicate {p.name}({', '.join(p.params)});" for p in self.predicates]
        lines += [f"skill {s.name}({', '.join(s.params)});" for s in self.skills]
        return "\n".join(lines) + "\n"
