"""Checks that hold with or without a domain signature: keywords, parameters, library files."""

import pytest

from pbrlang.lang.check import KEYWORDS, check
from pbrlang.lang.errors import PbrError
from pbrlang.lang.loader import load
from pbrlang.lang.parser import _lark, parse


def errors(src: str) -> list[tuple[int, int, str]]:
    with pytest.raises(PbrError) as e:
        check(parse(src), source=src)
    return [(d.line, d.column, d.message) for d in e.value.diagnostics]


def test_keywords_are_the_grammars():
    words = {str(t.pattern.value) for t in _lark().terminals if t.pattern.type == "str" and t.pattern.value.isalpha()}
    assert KEYWORDS == words


def test_duplicate_parameters():
    assert errors("def f(a, a) { pickUp(a); }\nf(x, x);") == [(1, 10, "parameter 'a' appears twice in 'f'")]


@pytest.mark.parametrize("word", sorted(KEYWORDS))
def test_keyword_as_procedure_name(word):
    ((line, col, msg),) = errors(f"def {word}() {{ move(); }}\nmove();")
    assert (line, col) == (1, 1) and msg == f"{word!r} is a keyword and cannot name a procedure"


def test_keyword_as_parameter_and_declared_names():
    assert errors("def f(while, if: T) { move(); }\nf(a, b);") == [
        (1, 7, "'while' is a keyword and cannot name a parameter"),
        (1, 14, "'if' is a keyword and cannot name a parameter"),
    ]
    found = errors("type T { a, not }\npredicate skip(T);\nskill or();\nmove();")
    assert [m for *_, m in found][:3] == [
        "'not' is a keyword and cannot name an object",
        "'skip' is a keyword and cannot name a predicate",
        "'or' is a keyword and cannot name a skill",
    ]


def library(tmp_path, files: dict[str, str]):
    for name, text in files.items():
        (tmp_path / f"{name}.pbr").write_text(text)
    return tmp_path


def load_error(path) -> tuple[str, int, int, str]:
    with pytest.raises(PbrError) as e:
        load(path)
    d = e.value.diagnostics[0]
    return (d.file, d.line, d.column, d.message)


def test_two_library_files_defining_one_procedure(tmp_path):
    lib = library(tmp_path, {"a": "def f() { move(); }\n", "b": "\ndef f() { turnLeft(); }\n",
                             "main": 'import "a";\nimport "b";\nf();\n'})
    file, line, col, msg = load_error(lib / "main.pbr")
    assert file == str(lib / "b.pbr") and (line, col) == (2, 1)
    assert msg == f"procedure 'f' is already defined in {lib / 'a.pbr'}"


def test_a_library_imported_twice_is_read_once(tmp_path):
    lib = library(tmp_path, {"a": "def f() { move(); }\n", "b": 'import "a";\ndef g() { f(); }\n',
                             "main": 'import "a";\nimport "b";\nimport "a";\ng();\n'})
    loaded = load(lib / "main.pbr")
    assert [p.name for p in loaded.imported] == ["f", "g"]


def test_library_procedures_get_the_same_structure_checks(tmp_path):
    lib = library(tmp_path, {"a": "def f(o, o) { move(); }\n", "main": 'import "a";\nf(x, x);\n'})
    assert load_error(lib / "main.pbr") == (str(lib / "a.pbr"), 1, 10, "parameter 'o' appears twice in 'f'")


@pytest.mark.parametrize("path", [".", "..", "a/", "sub/.", ""])
def test_import_that_names_no_file(tmp_path, path):
    (tmp_path / "main.pbr").write_text(f'import "{path}";\nmove();\n')
    file, line, col, msg = load_error(tmp_path / "main.pbr")
    assert (line, col) == (1, 1) and ("names a directory" in msg or "empty import path" in msg)


def test_import_name_too_long(tmp_path):
    (tmp_path / "main.pbr").write_text('import "' + "a" * 5000 + '";\nmove();\n')
    file, line, col, msg = load_error(tmp_path / "main.pbr")
    assert (line, col) == (1, 1) and "File name too long" in msg and len(msg) < 200


def test_library_procedures_are_checked_against_the_domain_where_they_are_written(tmp_path):
    """A library is written for a domain: an unknown skill, object or type in one of its
    procedures is an error at its own line in the library file, as the program's are."""
    from pbrlang.domains.base import make

    lib = library(tmp_path, {"a": "def f(o: thing) {\n  move();\n}\ndef g() {\n  flyAway();\n  put(key);\n}\n",
                             "main": 'import "a";\ng();\nfly();\n'})
    loaded = load(lib / "main.pbr")
    with pytest.raises(PbrError) as e:
        check(loaded.program, make("karel-maze").signature, imported=loaded.imported, origins=loaded.origins,
              file=loaded.file, source=loaded.source)
    found = [(d.file, d.line, d.column, d.message.split(" '")[0]) for d in e.value.diagnostics]
    assert found == [
        (str(lib / "a.pbr"), 1, 7, "unknown type"),
        (str(lib / "a.pbr"), 5, 3, "unknown skill or procedure"),
        (str(lib / "a.pbr"), 6, 3, "unknown object"),
        (str(lib / "main.pbr"), 3, 1, "unknown skill or procedure"),
    ], found
    # without a domain, a library's names are not the program's business
    check(loaded.program, imported=loaded.imported, origins=loaded.origins, file=loaded.file, source=loaded.source)
