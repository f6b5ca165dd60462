"""The printer: golden layouts, and the laws parse(print(p)) == p and fmt(fmt(s)) == fmt(s)."""

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from pbrlang.lang.parser import parse
from pbrlang.lang.printer import format_source, print_program
from tests.strategies import messy_source, programs

DATA = Path(__file__).parents[1] / "data"
GOLDEN = sorted((DATA / "fmt").glob("*.in.pbr"))
PAPER = sorted((DATA / "paper").glob("*.pbr"))


@pytest.mark.parametrize("path", GOLDEN, ids=lambda p: p.name.removesuffix(".in.pbr"))
def test_golden_layout(path):
    expected = path.with_name(path.name.replace(".in.pbr", ".out.pbr")).read_text()
    assert format_source(path.read_text()) == expected
    # the expected output is itself canonical and means the same program
    assert format_source(expected) == expected
    assert parse(expected) == parse(path.read_text())


@pytest.mark.parametrize("path", PAPER, ids=lambda p: p.stem)
def test_paper_programs_format_idempotently(path):
    src = path.read_text()
    once = format_source(src)
    assert format_source(once) == once
    assert parse(once) == parse(src)


def test_canonical_layout_of_fig26():
    src = (DATA / "paper" / "fig26_fourcorners.pbr").read_text()
    assert format_source(src) == (
        "while (not present(marker)) {\n"
        "    if (not frontIsClear()) {\n"
        "        put(marker);\n"
        "        turnLeft();\n"
        "    }\n"
        "    move();\n"
        "}\n"
    )


def test_annotations_can_be_left_out():
    prog = parse("@pre { a() } move(); @post { !a() }")
    assert print_program(prog, annotations=False) == "move();\n"
    assert "@pre { a() }" in print_program(prog)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(programs())
def test_law_parse_print_roundtrip(prog):
    assert parse(print_program(prog)) == prog


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_law_fmt_idempotent_on_messy_source(data):
    prog = data.draw(programs())
    src = messy_source(data.draw, prog)
    note(src)
    once = format_source(src)
    assert parse(src) == prog  # the messy layout means the generated program
    assert format_source(once) == once
