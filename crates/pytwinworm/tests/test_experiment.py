"""run_table(): the Rust Table 1, rendered by Rust; its rows, pandas, JSON."""

from __future__ import annotations

import json

import pytest

import pytwinworm as tw
from pytwinworm.experiment import CLASSES, CONTROLLERS, STATS


@pytest.fixture(scope="module")
def small() -> tw.Table:
    return tw.run_table(targets_per_class=3, repeats=2, seed=4)


def test_rows_and_render(small):
    assert len(small.rows) == len(CLASSES) * len(CONTROLLERS)
    for row in small.rows:
        assert set(STATS) <= set(row) and row["moves"] == 6
    text = str(small)
    assert text.startswith("Table 1, simulated") and text == small.render()
    assert "paper" in text and "fuzzy2" in text
    pd_row = small.get("friction-increase", "pd")
    assert pd_row["mean"] > 5  # PD stops short
    assert abs(small.get("random", "fuzzy2")["mean"]) <= 1
    assert small.protocol["targets_per_class"] == 3 and small.protocol["seed"] == 4
    assert 20 <= small.pdf_pole <= 120
    assert len(small.verdicts) == 3


def test_deterministic(small):
    again = tw.run_table(targets_per_class=3, repeats=2, seed=4)
    assert again == small and str(again) == str(small)
    other = tw.run_table(targets_per_class=3, repeats=2, seed=5)
    assert other != small


def test_json_round_trip(small):
    back = tw.Table.from_json(small.to_json())
    assert back == small
    doc = json.loads(small.to_json())
    assert doc["rows"][0]["class"] == "friction-increase"


def test_pandas_and_markdown(small):
    pd = pytest.importorskip("pandas")
    frame = small.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert frame.shape[0] == 12
    assert frame.loc[("friction-increase", "fuzzy2"), "paper_mean"] == 2.4
    md = small.to_markdown()
    assert md.count("\n") == 14 and "| friction-increase | fuzzy2 |" in md


def test_progress_and_friction_model():
    calls = []
    t = tw.run_table(tw.Plant(model="stribeck"), targets_per_class=1, repeats=1,
                     progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (12, 12)
    assert t.protocol["friction"] == "stribeck"


def test_controllers_and_design():
    base = tw.run_table(targets_per_class=2, repeats=1)
    stiff = tw.run_table(controllers={"pd": tw.PD(omega_n=140.0)}, targets_per_class=2,
                         repeats=1)
    assert abs(stiff.get("random", "pd")["mean"]) < abs(base.get("random", "pd")["mean"])
    same = tw.run_table(design=tw.Model.of_plant(tw.Plant()), targets_per_class=2, repeats=1)
    assert [r["class"] for r in same.rows] == [r["class"] for r in base.rows]


def test_paper_figures():
    paper = tw.Table.paper()
    assert {(r["class"], r["controller"]) for r in paper} == {
        (c, k) for c in CLASSES for k in ("fuzzy2", "pdf")}
    assert next(r for r in paper if r["class"] == "random" and r["controller"] == "pdf")[
        "average_deviation"] == 21.2
