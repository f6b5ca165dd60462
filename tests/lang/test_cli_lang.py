"""`pbrlang check` and `pbrlang fmt` on awkward files: links, BOMs, huge or endless input."""

import os
import subprocess
import sys

import pytest

from pbrlang.cli import main
from pbrlang.lang.source import MAX_SOURCE_BYTES


def run(capsys, *args):
    rc = main([str(a) for a in args])
    o, e = capsys.readouterr()
    return rc, o, e


def test_check_without_env_says_names_were_not_checked(tmp_path, capsys):
    p = tmp_path / "p.pbr"
    p.write_text("if (foo()) move();\n")
    rc, o, _ = run(capsys, "check", p)
    assert rc == 0 and "names not checked" in o and "--env" in o
    p.write_text("predicate foo();\nskill move();\nif (foo()) move();\n")
    rc, o, _ = run(capsys, "check", p)
    assert rc == 0 and "against its own declarations" in o


def test_fmt_through_a_symlink_edits_the_target(tmp_path, capsys):
    target = tmp_path / "real.pbr"
    target.write_text("move( ) ;\n")
    link = tmp_path / "link.pbr"
    link.symlink_to(target.name)
    rc, o, _ = run(capsys, "fmt", link)
    assert rc == 0 and "reformatted" in o
    assert link.is_symlink() and os.readlink(link) == target.name
    assert target.read_text() == "move();\n"


def test_fmt_drops_a_bom_and_check_accepts_it(tmp_path, capsys):
    p = tmp_path / "bom.pbr"
    p.write_bytes(b"\xef\xbb\xbfmove();\n")
    assert run(capsys, "check", p)[0] == 0
    assert run(capsys, "fmt", "--check", p)[0] == 1
    assert run(capsys, "fmt", p)[0] == 0
    assert p.read_bytes() == b"move();\n"


def test_fmt_reports_an_unwritable_file_cleanly(tmp_path, capsys):
    if os.geteuid() == 0:
        pytest.skip("root can write anywhere")
    d = tmp_path / "ro"
    d.mkdir()
    p = d / "p.pbr"
    p.write_text("move( ) ;\n")
    d.chmod(0o500)
    try:
        rc, _, e = run(capsys, "fmt", p)
    finally:
        d.chmod(0o700)
    assert rc == 2 and "cannot write" in e


def test_oversized_and_endless_input(tmp_path, capsys):
    big = tmp_path / "big.pbr"
    big.write_bytes(b"move();\n" * (MAX_SOURCE_BYTES // 8 + 1))
    for args in (("check", big), ("fmt", big), ("check", "/dev/zero")):
        rc, _, e = run(capsys, *args)
        assert rc == 2 and "larger than" in e and ":1:1: error" in e
    assert big.stat().st_size > MAX_SOURCE_BYTES  # untouched


def test_fmt_stdin_is_bounded():
    r = subprocess.run([sys.executable, "-m", "pbrlang", "fmt", "-"], input=b"move();" * (MAX_SOURCE_BYTES // 7 + 1),
                       capture_output=True, timeout=60)
    assert r.returncode == 2 and b"larger than" in r.stderr and b"Traceback" not in r.stderr


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("??C" + "9" * 4400 + "\n", "hole number too long"),
        ('import "' + "a" * 5000 + '";\nmove();\n', "File name too long"),
        ('import ".";\nmove();\n', "names a directory"),
        ("def f(a, a) { pickUp(a); }\nf(marker, marker);\n", "appears twice"),
        ("def while() { move(); }\nmove();\n", "is a keyword"),
        ("if (frontIsClear()) move();" + " else if (frontIsClear()) move();" * 200 + "\n", None),
    ],
    ids=["hole-digits", "import-too-long", "import-dot", "dup-param", "keyword-proc", "else-if-chain"],
)
def test_internal_errors_are_now_clean(tmp_path, capsys, text, fragment):
    p = tmp_path / "p.pbr"
    p.write_text(text)
    for cmd in (["check", p], ["check", p, "--env", "karel-cleanhouse"]):
        rc, _, e = run(capsys, *cmd)
        if fragment is None:
            assert rc == 0 and not e
        else:
            assert rc == 2 and fragment in e and "internal error" not in e and len(e.splitlines()) <= 10, e
    rc, _, e = run(capsys, "fmt", "--check", p)  # fmt parses only: imports and names are check's job
    assert "internal error" not in e and (rc == 2) == (fragment == "hole number too long")


def test_a_long_else_if_chain_runs(tmp_path, capsys):
    p = tmp_path / "p.pbr"
    p.write_text("if (not frontIsClear()) turnLeft();" + " else if (not frontIsClear()) turnLeft();" * 999
                 + " else move();\n")
    rc, o, e = run(capsys, "run", p, "--env", "karel-maze", "--seeds", "2", "--json")
    assert rc == 0, e


def test_errors_in_a_file_with_a_bom_point_at_the_right_column(tmp_path, capsys):
    p = tmp_path / "bom.pbr"
    p.write_bytes(b"\xef\xbb\xbfpickUp(nothing);\n")
    rc, _, e = run(capsys, "check", p, "--env", "karel-cleanhouse")
    assert rc == 2 and f"{p}:1:1: error: unknown object 'nothing'" in e
    assert "\ufeff" not in e


def test_an_import_through_a_symlink_loop_is_a_positioned_error(tmp_path, capsys):
    """a.pbr -> b.pbr -> a.pbr: the import cannot be resolved; say so at the import, exit 2."""
    (tmp_path / "a.pbr").symlink_to("b.pbr")
    (tmp_path / "b.pbr").symlink_to("a.pbr")
    main_file = tmp_path / "m.pbr"
    main_file.write_text('import "a";\nmove();\n')
    rc, o, e = run(capsys, "check", main_file)
    assert rc == 2, (o, e)
    assert "m.pbr:1:1" in e and "loop" in e and "internal error" not in e
