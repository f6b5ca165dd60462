"""The methods of ``pbrlang synth --method``: PBR and the paper's baselines and ablations (§5.1).

One registry for the command line (names, help, which take a sketch) and the
driver (labels, dispatch); it imports nothing heavy, so building the CLI's
parser stays fast.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Method:
    """A ``--method``: its name, the paper's label, and what it does with a given sketch."""

    name: str
    label: str
    sketch: str
    """``required`` (it completes the given loop sketch), ``optional`` (it completes a
    given one, else searches for sketches) or ``none`` (it searches for its own)."""
    summary: str


METHODS = {m.name: m for m in (
    Method("pbr", "PBR", "none", "MCTS over loop sketches (PBR_Sket) + PBR_Prog"),
    Method("prog", "Sket+PBR_Prog", "required", "PBR_Prog on the given sketch"),
    Method("enums", "EnumS", "none", "complete programs by increasing cost"),
    Method("enumr", "EnumR", "none", "partial programs best-first by reward"),
    Method("sket+enumr", "PBR_Sket+EnumR", "optional", "EnumR on the given sketch (Sket+EnumR), else on MCTS sketches"),
    Method("enums+prog", "EnumS+PBR_Prog", "none", "loop sketches by increasing cost + PBR_Prog"),
)}
"""The methods of ``--method`` (the CLI's and the driver's one list): PBR and the
paper's baselines and ablations (§5.1)."""

METHOD_ALIASES = {"sket+prog": "prog"}


def default_method(sketch: str | None) -> str:
    return "prog" if sketch is not None else "pbr"


def method_label(method: str, sketch: str | None) -> str:
    if method == "sket+enumr" and sketch is not None:
        return "Sket+EnumR"
    return METHODS[method].label
