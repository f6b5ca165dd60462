"""The limits the language side enforces, each a positioned error rather than a crash."""

import pytest

from pbrlang.lang import ast as A
from pbrlang.lang.check import check
from pbrlang.lang.errors import PbrError
from pbrlang.lang.parser import MAX_ELSE_IF, MAX_HOLE_DIGITS, MAX_NESTING, parse
from pbrlang.lang.printer import print_program
from pbrlang.lang.source import MAX_SOURCE_BYTES, read_source


def chain(n: int) -> str:
    return "if (frontIsClear()) move();" + " else if (leftIsClear()) turnLeft();" * (n - 1) + "\n"


def test_else_if_chains_are_not_nesting():
    prog = parse(chain(MAX_NESTING + 1))
    (s,) = prog.body
    assert isinstance(s, A.If) and isinstance(s.orelse[0], A.If)


def test_a_long_else_if_chain_prints_compares_hashes_and_checks():
    src = chain(MAX_ELSE_IF)
    prog = parse(src)
    text = print_program(prog)
    assert text.count("} else if (leftIsClear()) {") == MAX_ELSE_IF - 1
    again = parse(text)
    assert again == prog and hash(again) == hash(prog)
    assert again != parse(chain(MAX_ELSE_IF - 1))
    check(prog)


def test_else_if_chain_length_is_bounded():
    with pytest.raises(PbrError, match="else-if chain too long") as e:
        parse(chain(MAX_ELSE_IF + 1))
    assert (e.value.diagnostics[0].line, e.value.diagnostics[0].column) == (1, 1)


def test_nesting_inside_a_chain_still_counts():
    n = MAX_NESTING - 1  # the if holding them is the last level
    inner = "while (a()) {" * n + "x();" + "}" * n
    assert parse(f"if (a()) x(); else if (b()) {{ {inner} }}").body
    with pytest.raises(PbrError, match="nesting too deep"):
        parse(f"if (a()) x(); else if (b()) {{ if (c()) {{ {inner} }} }}")
    # an else holding more than one statement nests
    with pytest.raises(PbrError, match="nesting too deep"):
        parse("if (a()) x(); else { x(); " * (MAX_NESTING + 1) + "x();" + "}" * (MAX_NESTING + 1))


def test_annotated_else_if_nests():
    link = " else @pre { a() } if (b()) x();"
    assert parse("if (a()) x();" + link * (MAX_NESTING - 1)).body
    with pytest.raises(PbrError, match="nesting too deep"):
        parse("if (a()) x();" + link * MAX_NESTING)


def test_chain_equality_sees_every_link():
    a = parse("if (a()) x(); else if (b()) y(); else if (c()) z(); else w();").body[0]
    b = parse("if (a()) x(); else if (b()) y(); else if (c()) z(); else v();").body[0]
    c = parse("if (a()) x(); else if (b()) y(); else if (c()) z();").body[0]
    assert a != b and a != c and b != c
    assert a == parse("if (a()) { x(); } else { if (b()) y(); else { if (c()) z(); else w(); } }").body[0]
    assert len({a, b, c, parse("if (a()) x(); else if (b()) y(); else if (c()) z(); else w();").body[0]}) == 3


@pytest.mark.parametrize("digits", [MAX_HOLE_DIGITS + 1, 4301, 5000])
def test_hole_number_too_long(digits):
    with pytest.raises(PbrError, match="hole number too long") as e:
        parse("move();\n??C" + "9" * digits)
    assert (e.value.diagnostics[0].line, e.value.diagnostics[0].column) == (2, 1)


def test_hole_number_at_the_limit_and_leading_zeros():
    assert parse("??C" + "9" * MAX_HOLE_DIGITS).body == (A.Hole("C", 10**MAX_HOLE_DIGITS - 1),)
    assert parse("??C0007").body == (A.Hole("C", 7),)
    with pytest.raises(PbrError, match="hole number too long"):
        parse("??C" + "0" * 5000 + "7")


def test_file_size_is_bounded(tmp_path):
    big = tmp_path / "big.pbr"
    big.write_bytes(b"move();\n" * (MAX_SOURCE_BYTES // 8 + 1))
    with pytest.raises(PbrError, match="larger than") as e:
        read_source(big)
    assert (e.value.diagnostics[0].line, e.value.diagnostics[0].column) == (1, 1)
    ok = tmp_path / "ok.pbr"
    ok.write_bytes(b"x" * MAX_SOURCE_BYTES)
    assert len(read_source(ok)) == MAX_SOURCE_BYTES


def test_endless_input_ends_at_once():
    with pytest.raises(PbrError, match="larger than"):
        read_source("/dev/zero")
