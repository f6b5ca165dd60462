"""One definition of a line end (``\\n``, optionally after ``\\r``) for lexer, printer and errors.

A ``//`` comment runs to ``\\n``; every other character that ``str.splitlines``
treats as a line break must stay inside the comment when the program is formatted.
"""

import pytest

from pbrlang.lang.errors import PbrError
from pbrlang.lang.parser import parse
from pbrlang.lang.printer import format_source

# Every character str.splitlines() breaks at, except "\n" itself.
NOT_LINE_ENDS = ["\r", "\v", "\f", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"]


@pytest.mark.parametrize("ch", NOT_LINE_ENDS, ids=lambda c: f"U+{ord(c):04X}")
def test_line_comment_keeps_non_newline_breaks(ch):
    src = f"move();\n// x{ch}turnLeft();\nmove();\n"
    prog = parse(src)
    assert [s.name for s in prog.body] == ["move", "move"]
    once = format_source(src)
    assert parse(once) == prog and format_source(once) == once
    assert f"// x{ch}turnLeft();" in once


@pytest.mark.parametrize("ch", NOT_LINE_ENDS, ids=lambda c: f"U+{ord(c):04X}")
def test_header_comment_with_break_stays_a_comment(ch):
    src = f"// header{ch}.pbr is the extension\nmove();\n"
    once = format_source(src)
    assert parse(once) == parse(src)


@pytest.mark.parametrize("ch", NOT_LINE_ENDS, ids=lambda c: f"U+{ord(c):04X}")
def test_block_comment_text_is_kept_verbatim(ch):
    src = f"/* a{ch}b\nc */\nmove();\n"
    once = format_source(src)
    assert f"/* a{ch}b\nc */" in once and format_source(once) == once


def test_crlf_files_format_to_lf_with_the_same_meaning():
    src = "// lead\r\nwhile (frontIsClear()) {\r\n    move(); // step\r\n}\r\n/* a\r\n b */\r\nturnLeft();\r\n"
    once = format_source(src)
    assert "\r" not in once
    assert parse(once) == parse(src)
    assert once == "// lead\nwhile (frontIsClear()) {\n    move();  // step\n}\n/* a\n b */\nturnLeft();\n"


def test_error_lines_count_only_newlines():
    with pytest.raises(PbrError) as e:
        parse("// a\u2028b\nmove();\n%")
    d = e.value.diagnostics[0]
    assert (d.line, d.column) == (3, 1)
    assert "\n    %\n" in e.value.render()


def test_bom_is_skipped_and_dropped_by_fmt():
    src = "\ufeffmove(); // hi\n"
    assert parse(src).body == parse("move();").body
    assert format_source(src) == "move();  // hi\n"
    with pytest.raises(PbrError) as e:
        parse("\ufeffmove();\n%")
    assert (e.value.diagnostics[0].line, e.value.diagnostics[0].column) == (2, 1)


def test_bom_elsewhere_is_an_error():
    with pytest.raises(PbrError, match="unexpected character"):
        parse("move();\ufeff")
