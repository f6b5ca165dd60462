"""Every relative link in README.md and docs/ names a file that exists (and, with a #fragment
into a Markdown file, one of its headings); no page speaks of how the work was done."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", ROOT / "CHANGELOG.md", ROOT / "results" / "README.md",
        *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def _anchor(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[`*_]", "", heading.strip().lstrip("#").strip()).lower()
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def _links(page: Path) -> list[str]:
    text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)  # links in code blocks are code
    return [m for m in LINK.findall(text) if not re.match(r"[a-z]+:", m)]


@pytest.mark.parametrize("page", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(page):
    bad = []
    for link in _links(page):
        path, _, fragment = link.partition("#")
        target = (page.parent / path).resolve() if path else page
        if not target.exists():
            bad.append(link)
        elif fragment and target.suffix == ".md":
            anchors = {_anchor(line) for line in target.read_text().splitlines() if line.startswith("#")}
            if fragment not in anchors:
                bad.append(link)
    assert not bad, f"{page.name}: broken links {bad}"


def test_docs_do_not_speak_of_sessions():
    hits = [str(p.relative_to(ROOT)) for p in (ROOT / "docs").rglob("*.md") if "session" in p.read_text().lower()]
    assert not hits


def test_the_frozenlake_trace_on_the_domain_page_is_what_run_prints(capsys, monkeypatch):
    """docs/domains/writing-a-domain.md shows `pbrlang run ... --trace` of the example; the
    trace table (all but the timing line) must be the one run prints today."""
    import sys

    from pbrlang.cli import main
    from pbrlang.domains import base

    monkeypatch.syspath_prepend(str(ROOT / "examples" / "frozenlake"))
    import pbrlang_frozenlake

    base.registered()
    with pytest.MonkeyPatch.context() as m:
        m.setattr(base, "_REGISTRY", dict(base._REGISTRY))
        if "frozenlake" not in base._REGISTRY:
            pbrlang_frozenlake.register_domains()
        m.setenv("COLUMNS", "80")
        monkeypatch.chdir(ROOT)
        assert main(["run", "examples/frozenlake/frozenlake.pbr", "--env", "frozenlake", "--seed", "0", "--trace"]) == 0
    printed = capsys.readouterr().out
    page = (ROOT / "docs" / "domains" / "writing-a-domain.md").read_text()
    command = "$ pbrlang run examples/frozenlake/frozenlake.pbr --env frozenlake --seed 0 --trace\n"
    shown = page[page.index(command) + len(command):]
    shown = shown[: shown.index("```")]
    trace = lambda text: [ln.rstrip() for ln in text[: text.index("on frozenlake (")].splitlines()]  # noqa: E731
    assert trace(printed) == trace(shown), sys.stderr  # the summary's widths follow its timing
