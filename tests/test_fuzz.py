"""Mutated programs through parse -> check -> fmt -> parse -> run: no internal error, fmt keeps meaning.

Seeded and bounded by a count of cases (not by time), so every run checks the
same programs; ``benchmarks/fuzz.py`` runs the same fuzzer at a larger count.
"""

import pytest

from pbrlang.cli import main
from tests.fuzzing import corpus, fuzz

CASES = 6000
SEED = 0


@pytest.fixture(scope="module")
def report():
    return fuzz(CASES, SEED, keep_rejected=12)


def test_corpus_has_every_shipped_program():
    files = {p.as_posix() for p in corpus()}
    assert any("programs/karel/" in f for f in files) and any("tests/data/paper/" in f for f in files)


def test_no_internal_error_and_fmt_keeps_meaning(report):
    assert not report.failures, f"{len(report.failures)} failing cases; the first:\n" + "\n\n".join(report.failures[:3])


def test_the_cases_reach_every_stage(report):
    c = report.counts
    assert c["cases"] == CASES
    assert c["rejected"] > CASES // 10 and c["parsed"] > CASES // 10
    assert c["formatted"] == c["parsed"] and c["run"] > CASES // 20


def test_fmt_leaves_files_with_syntax_errors_byte_identical(report, tmp_path, capsys):
    assert len(report.rejected_sources) == 12
    for k, (name, source) in enumerate(report.rejected_sources):
        p = tmp_path / f"case{k}.pbr"
        p.write_bytes(source.encode("utf-8", "surrogatepass"))
        before = p.read_bytes()
        assert main(["fmt", str(p)]) == 2, name
        assert p.read_bytes() == before, name
        _, err = capsys.readouterr()
        assert "error" in err and "internal error" not in err, (name, err)
