"""One set of defaults: ``tw.run_table`` and ``twinworm reproduce`` print the same table, and
write the same JSON, for the same arguments (both start from ``twinworm_lab::defaults``)."""

from __future__ import annotations

import json
import pathlib

import pytest

import pytwinworm as tw

import _cli

SMALL = {"targets_per_class": 2, "repeats": 2}
SMALL_ARGS = ["--targets", "2", "--repeats", "2", "--quiet"]


def reproduce(tmp_path: pathlib.Path, *args: str) -> tuple[str, str]:
    """``reproduce`` with the small protocol: (stdout, the --json document)."""
    path = tmp_path / "table.json"
    out = _cli.run("reproduce", *SMALL_ARGS, *args, "--json", str(path))
    return out, path.read_text(encoding="utf-8")


def without_verdicts(document: str) -> dict:
    """A Python table document as the CLI writes it (the CLI has no ``verdicts`` member)."""
    doc = json.loads(document)
    doc.pop("verdicts")
    return doc


@pytest.mark.parametrize("cli_args, py_args", [
    # The defaults: a model identified on the simulator first.
    (["--plant", "rigid"], {}),
    (["--plant", "rigid", "--seed", "3"], {"seed": 3}),
    (["--plant", "rigid", "--true-model"], {"design": "true"}),
    (["--plant", "rigid", "--friction", "lugre"], {"plant": tw.Plant(model="lugre")}),
    (["--plant", "compliant"], {"plant": "compliant"}),
    (["--plant", "compliant", "--compliance-filter", "notch"],
     {"plant": "compliant", "compliance_filter": "notch"}),
], ids=["default", "seed", "true-model", "lugre", "compliant", "notch"])
def test_one_plant_same_table_and_json(tmp_path, cli_args, py_args):
    out, document = reproduce(tmp_path, *cli_args)
    table = tw.run_table(**SMALL, **py_args)
    assert isinstance(table, tw.Table)
    assert out == table.render()
    assert json.loads(document) == without_verdicts(table.to_json())
    assert tw.Table.from_json(document) == table


def test_the_default_both_plants_same_tables_and_json(tmp_path):
    out, document = reproduce(tmp_path)
    tables = tw.run_table("both", **SMALL)
    assert isinstance(tables, tw.Tables) and list(tables) == ["rigid", "compliant"]
    # Everything reproduce prints: each table, then them side by side.
    assert out == str(tables)
    read = tw.Table.from_json(document)
    assert isinstance(read, tw.Tables) and read == tables
    cli_doc = json.loads(document)
    assert set(cli_doc) == {"rigid", "compliant"}
    for plant, table in tables.items():
        assert cli_doc[plant] == without_verdicts(table.to_json())
    assert tw.Tables.from_json(tables.to_json()) == tables
    assert "compliant" in tables["compliant"].protocol["plant"]


def test_a_model_file_is_the_same_design_from_both(tmp_path):
    model = tw.identify(tw.Plant(), seed=2).model
    path = tmp_path / "model.toml"
    model.save(path)
    out, document = reproduce(tmp_path, "--plant", "rigid", "--model", str(path))
    table = tw.run_table(**SMALL, design=tw.Model.load(path))
    assert out == table.render()
    assert json.loads(document) == without_verdicts(table.to_json())


def test_design_keywords_say_which_model():
    identified = tw.run_table(**SMALL)
    again = tw.run_table(**SMALL, design="identified")
    true = tw.run_table(**SMALL, design="true")
    as_given = tw.run_table(**SMALL, design=None)
    assert identified == again
    # The true model and the identified one differ a little (the identified inertia is
    # within a fraction of a percent), enough to change the fuzzy gain bound, hence
    # the table's documents differ while their shapes agree.
    assert [r["class"] for r in true.rows] == [r["class"] for r in identified.rows]
    assert true.to_json() != identified.to_json()
    assert as_given.to_json() != true.to_json()
    with pytest.raises(ValueError, match="design"):
        tw.run_table(**SMALL, design="guessed")
    with pytest.raises(ValueError, match="compliance_filter"):
        tw.run_table(**SMALL, design=None, compliance_filter="notch")
    with pytest.raises(ValueError, match="compliance_filter"):
        tw.run_table(**SMALL, compliance_filter="comb")
    with pytest.raises(ValueError, match="plant"):
        tw.run_table("flexible", **SMALL)
    with pytest.raises(ValueError, match="mcap"):
        tw.run_table("both", **SMALL, mcap="x.mcap")


def test_from_json_refuses_other_documents():
    with pytest.raises(ValueError, match="table"):
        tw.Table.from_json('{"rigid": {"rows": 1}}')
    with pytest.raises(ValueError, match="table"):
        tw.Tables.from_json('{"flexible": {}}')
