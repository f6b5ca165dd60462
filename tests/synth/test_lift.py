"""Lifting a program to a library procedure (Fig. 18), importing and running it."""

from pathlib import Path

from pbrlang.domains.base import make
from pbrlang.lang.loader import load
from pbrlang.lang.parser import parse
from pbrlang.lang.printer import print_program
from pbrlang.runtime.evaluate import SerialEvaluator
from pbrlang.synth.lift import lift, write_procedure
from tests.cli.test_cli import pbr

PROGRAMS = Path(__file__).parents[2] / "programs" / "karel"


def test_objects_become_typed_parameters_fig18():
    sig = make("karel-cleanhouse").signature
    prog = load(PROGRAMS / "cleanhouse.pbr").program
    lifted = lift(prog, "skill_1", sig)
    text = print_program(parse(print_program(type(prog)(procedures=(lifted.procedure,)))), annotations=False)
    assert text.startswith("def skill_1(o1: Marker) {\n    while (not present(o1)) {")
    assert "pickUp(o1);" in text and "marker" not in text
    assert lifted.objects == ("marker",) and lifted.call().args == ("marker",)


def test_lifted_procedure_is_imported_and_runs_as_the_original(tmp_path):
    domain = make("karel-cleanhouse")
    lib = tmp_path / "lib"
    path = write_procedure(lift(load(PROGRAMS / "cleanhouse.pbr").program, "skill_1", domain.signature), lib,
                           header="lifted from cleanhouse")
    assert path.read_text().startswith("// lifted from cleanhouse\ndef skill_1(")
    main = lib / "main.pbr"
    main.write_text('import "skill_1";\n\nskill_1(marker);\n')
    loaded = load(main)
    ev = SerialEvaluator().evaluate(loaded.linked(), domain, range(50))
    assert ev.mean_reward == 1.0
    r = pbr("run", main, "--env", "karel-cleanhouse", "--seeds", "20", "--json", "--no-episodes")
    assert r.returncode == 0, r.stderr
    import json
    assert json.loads(r.stdout)["mean_reward"] == 1.0
