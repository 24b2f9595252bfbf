"""Native results cross as Python objects, not as JSON text parsed again in Python.

Each check also pins the objects to what the serde form of the Rust type says (the JSON
document, the model file's TOML, the log's JSON messages): the same keys, in the same order,
with the same values bit for bit.
"""

from __future__ import annotations

import io
import json
import math
import pickle
import sys
from typing import Any

import pytest
from mcap.reader import make_reader

import pytwinworm as tw
from pytwinworm import _pytwinworm as native


def same(a: Any, b: Any) -> bool:
    """Equal, with dict keys in the same order and floats identical (NaN as NaN)."""
    if isinstance(a, dict):
        return (isinstance(b, dict) and list(a) == list(b)
                and all(same(a[k], b[k]) for k in a))
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(map(same, a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a.hex() == b.hex() or (math.isnan(a) and math.isnan(b))
    return type(a) is type(b) and a == b


def test_run_table_returns_the_rust_table():
    data = native.run_table(targets_per_class=1, repeats=1)
    assert isinstance(data, native.TableData) and not isinstance(data, str)
    doc = json.loads(data.to_json())
    rows = [{"class": r["class"], "controller": r["controller"], **r["stats"]}
            for r in doc["rows"]]
    assert same(data.rows, rows)
    assert same(data.protocol, doc["protocol"]) and same(data.verdicts, doc["verdicts"])
    assert data.pdf_pole.hex() == doc["pdf_pole"].hex()
    table = tw.Table(data)
    assert same(table.rows, rows) and str(table) == data.render()
    back = native.TableData.from_json(data.to_json())
    assert back == data and back.to_json() == data.to_json()
    assert pickle.loads(pickle.dumps(data)) == data


def test_model_fields_are_a_dict_in_the_file_order():
    m = tw.Model.of_plant(tw.Plant(inertia=2.5))
    fields = native.model_dict(m.to_toml())
    assert isinstance(fields, dict)
    if sys.version_info >= (3, 11):
        import tomllib

        assert same(m.to_dict(), tomllib.loads(m.to_toml()))
    assert m.to_dict() is not m.to_dict() and m.inertia == 2.5


def test_identification_is_a_dict(tmp_path):
    path = tmp_path / "id.mcap"
    tw.identify(seed=2, mcap=path)
    found = native.identify_mcap(str(path))
    assert isinstance(found, dict) and set(found) == {"model_toml", "inertia"}
    assert list(found["inertia"]) == ["pairs", "std_error", "value"]
    assert isinstance(found["inertia"]["pairs"], int)
    model = tw.Model(found["model_toml"])
    assert model.report is not None
    if sys.version_info >= (3, 11):
        import tomllib

        assert same(model.to_dict(), tomllib.loads(found["model_toml"]))


def test_log_moves_are_the_messages(tmp_path):
    path = tmp_path / "moves.mcap"
    tw.run_table(targets_per_class=1, repeats=1, mcap=path)
    raw = native.read_mcap_columns(str(path))
    assert isinstance(raw["moves"], list) and all(isinstance(m, dict) for m in raw["moves"])
    reader = make_reader(io.BytesIO(path.read_bytes()))
    messages = [json.loads(m.data) for _, _, m in
                reader.iter_messages(topics=["/twinworm/move"], log_time_order=False)]
    assert len(messages) == 12
    assert same(tw.read_mcap(path).moves, messages)


@pytest.mark.parametrize("bad", ["{}", "[]", "not json"])
def test_table_documents_are_read_by_the_rust_type(bad):
    with pytest.raises(ValueError, match="table: not a Table 1 JSON document"):
        native.TableData.from_json(bad)
    with pytest.raises(ValueError, match="table"):
        tw.Table(bad)
