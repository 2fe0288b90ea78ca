"""coco.check and coco.query against `coco check --format json` and `coco query` on the examples."""

import json
import pathlib

import pytest

import coco
from conftest import EXAMPLES, REPO, TESTBED

ALARM = EXAMPLES / "problog" / "alarm.pl"

BAD_PROGRAM = """\
rule(X) :- nope(X).
0.4 :: a.
1.5 :: b.
query(rule(1)).
"""


def cli_answers(run_coco, *args):
    """`coco query` output as {atom: 12-decimal text}."""
    lines = run_coco("query", *args).stdout.splitlines()
    return dict(line.split(": ", 1) for line in lines)


def test_examples_check_clean():
    programs = sorted(EXAMPLES.rglob("*.coco"))
    assert programs, "no examples found"
    for program in programs:
        assert coco.check(program) == [], program


def test_check_positions_equal_the_cli(run_coco, tmp_path):
    path = tmp_path / "bad.coco"
    path.write_text(BAD_PROGRAM)
    cli = json.loads(run_coco("check", "--format", "json", path, check=False).stdout)
    ours = coco.check(path)
    assert len(ours) == len(cli) >= 2
    for mine, theirs in zip(ours, cli):
        for field in ("code", "severity", "message", "line", "column", "end_line", "end_column", "help", "notes"):
            assert getattr(mine, field) == theirs[field], field
        assert mine.file == str(path)
    # The same program given as text: same problems, in the source named <string>.
    as_text = coco.check(BAD_PROGRAM)
    assert [(d.code, d.line, d.column) for d in as_text] == [(d.code, d.line, d.column) for d in ours]
    assert {d.file for d in as_text} == {"<string>"}
    assert any(d.code == "E0101" and (d.line, d.column) == (1, 12) for d in ours)


def test_query_equals_the_cli(run_coco):
    cli = cli_answers(run_coco, ALARM)
    ours = coco.query(ALARM)
    assert list(ours) == list(cli)
    assert {atom: f"{p:.12f}" for atom, p in ours.items()} == cli


def test_query_with_queries_and_evidence_equals_the_cli(run_coco):
    cli = cli_answers(
        run_coco, ALARM, "--query", "burglary", "--query", "alarm", "--evidence", "calls(mary)=false"
    )
    ours = coco.query(ALARM, queries=["burglary", "alarm"], evidence={"calls(mary)": False})
    assert {atom: f"{p:.12f}" for atom, p in ours.items()} == cli
    # Evidence changes the answer, so the comparison above is not of two unconditioned runs.
    assert ours["burglary"] != coco.query(ALARM, queries="burglary")["burglary"]
    # Pairs work as a mapping does.
    assert coco.query(ALARM, queries="burglary", evidence=[("calls(mary)", False)]) == {
        "burglary": ours["burglary"]
    }


def test_query_of_text_and_of_a_program_object():
    text = "0.3::a. 0.5::b. c :- a; b. query(c)."
    assert coco.query(text) == pytest.approx({"c": 1 - 0.7 * 0.5}, abs=1e-15)
    program = coco.Program(TESTBED / "testbed.coco")
    with pytest.raises(ValueError, match="no `query/1` directive"):
        coco.query(program)
    with pytest.raises(coco.CocoError) as raised:
        coco.query(program, queries="constitution(x, z)")
    assert any("map" in d.message or "map" in (d.help or "") for d in raised.value.diagnostics)


def test_errors_raise_with_diagnostics():
    with pytest.raises(coco.CocoError) as raised:
        coco.query(BAD_PROGRAM)
    codes = [d.code for d in raised.value.diagnostics]
    assert "E0101" in codes
    assert "nope" in str(raised.value)
    with pytest.raises(coco.CocoError) as raised:
        coco.query(ALARM, queries="alarm(", evidence=None)
    assert raised.value.diagnostics[0].file.startswith("--query")
    with pytest.raises(coco.CocoError) as raised:
        coco.query("0.5::a. 0.5::b. c :- a, b. query(a).", evidence={"c": True, "b": False})
    assert "E0403" in [d.code for d in raised.value.diagnostics]


def test_bad_arguments_raise_the_matching_exception(tmp_path):
    with pytest.raises(FileNotFoundError):
        coco.check(tmp_path / "missing.coco")
    with pytest.raises(FileNotFoundError):
        coco.check("missing.coco")
    with pytest.raises(IsADirectoryError):
        coco.check(tmp_path)
    not_utf8 = tmp_path / "latin1.coco"
    not_utf8.write_bytes(b"a.\n\xff\xfe :- b.\n")
    with pytest.raises(ValueError):
        coco.check(not_utf8)
    with pytest.raises(TypeError):
        coco.check(42)
    with pytest.raises(TypeError):
        coco.query(ALARM, queries=[1, 2])
    with pytest.raises(TypeError):
        coco.query(ALARM, evidence={"alarm": "yes"})
    assert pathlib.Path(REPO).is_dir()
