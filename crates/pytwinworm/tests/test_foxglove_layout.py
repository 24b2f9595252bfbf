"""The Foxglove layout in docs/foxglove opens any ``reproduce --mcap`` log: every topic and
field path it references exists in such a log (plots: a number in some message), its panel
tree names only configured panels, and the log's ``/twinworm/log`` channel is Foxglove's
``foxglove.Log``: one line per move summary, levels as Foxglove numbers them. The messages
are decoded as Foxglove decodes them: JSON, and the protobuf samples from the
FileDescriptorSet in their schema (``_mcap``)."""

from __future__ import annotations

import json
import math
import pathlib
import re
from typing import Any, Dict, Iterator, List, Tuple

import pytest
from mcap.reader import make_reader

import _cli
import _mcap

LAYOUT = _cli.REPO / "docs" / "foxglove" / "twinworm-layout.json"
#: foxglove.Log levels: UNKNOWN, DEBUG, INFO, WARNING, ERROR, FATAL.
LEVELS = range(0, 6)


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> Dict[str, Any]:
    """Channels (topic → schema name, its top-level fields, its encoding) and messages
    (topic → decoded bodies) of a small default ``reproduce --mcap`` log (both plants, an
    identified design)."""
    path = tmp_path_factory.mktemp("foxglove") / "reproduce.mcap"
    _cli.run("reproduce", "--quiet", "--targets", "1", "--repeats", "1", "--mcap", str(path))
    channels: Dict[str, Tuple[str, set, str]] = {}
    messages: Dict[str, List[Dict[str, Any]]] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, _, body in _mcap.decoded(reader.iter_messages(log_time_order=False)):
            if channel.topic not in channels:
                channels[channel.topic] = (schema.name, _mcap.schema_fields(schema),
                                           schema.encoding)
            messages.setdefault(channel.topic, []).append(body)
    return {"channels": channels, "messages": messages}


def leaves(tree: Any) -> Iterator[str]:
    """The panel ids of a layout tree (strings, or splits with ``first``/``second``)."""
    if isinstance(tree, str):
        yield tree
    else:
        yield from leaves(tree["first"])
        yield from leaves(tree["second"])


def referenced(layout: Dict[str, Any]) -> Iterator[Tuple[str, str, str]]:
    """(panel id, topic, field path) of every message path the panels read ("" for a
    whole topic)."""
    for panel, config in layout["configById"].items():
        kind = panel.split("!")[0]
        if kind == "Plot":
            for p in config["paths"]:
                topic, _, field = p["value"].partition(".")
                yield panel, topic, field
        elif kind == "RosOut":
            yield panel, config["topicToRender"], ""
        elif kind == "RawMessages":
            topic, _, field = config["topicPath"].partition(".")
            yield panel, topic, field
        else:
            raise AssertionError(f"{panel}: a panel type this check does not know")


def lookup(message: Any, field: str) -> Any:
    """The value at a dotted field path (no filters, no indexing: the layout uses none)."""
    for part in field.split("."):
        if not isinstance(message, dict) or part not in message:
            raise KeyError(field)
        message = message[part]
    return message


def test_every_topic_and_field_of_the_layout_is_in_a_reproduce_log(log):
    layout = json.loads(LAYOUT.read_text(encoding="utf-8"))
    assert sorted(leaves(layout["layout"])) == sorted(layout["configById"])
    refs = list(referenced(layout))
    assert {panel.split("!")[0] for panel, _, _ in refs} >= {"Plot", "RosOut"}
    for panel, topic, field in refs:
        assert topic in log["channels"], f"{panel}: no channel {topic}"
        assert not re.search(r"[{}\[\]@]", field), f"{panel}: {field} (filters are not checked)"
        if not field:
            continue
        _, fields, _ = log["channels"][topic]
        assert field.split(".")[0] in fields, f"{panel}: {topic} schema lacks {field}"
        values = [lookup(m, field) for m in log["messages"][topic]]
        if panel.startswith("Plot"):
            numbers = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
            assert numbers and all(math.isfinite(v) for v in numbers), f"{panel}: {field}"


def test_one_plot_per_panel_covering_the_loop(log):
    layout = json.loads(LAYOUT.read_text(encoding="utf-8"))
    plots = {p: c for p, c in layout["configById"].items() if p.startswith("Plot")}
    assert all(len(c["paths"]) == 1 for c in plots.values())
    fields = {c["paths"][0]["value"] for c in plots.values()}
    assert fields == {"/twinworm/sample." + f for f in
                      ("error_counts", "torque", "kp_ratio", "velocity", "friction_level")}


def test_the_log_channel_is_foxglove_log_with_a_line_per_move(log):
    name, fields, encoding = log["channels"]["/twinworm/log"]
    assert (name, encoding) == ("foxglove.Log", "jsonschema")
    assert fields == {"timestamp", "level", "message", "name", "file", "line"}
    lines = log["messages"]["/twinworm/log"]
    moves = log["messages"]["/twinworm/move"]
    # No fault in a default run: one line per move summary, in the same order.
    assert len(lines) == len(moves) == 2 * 4 * 3
    for line, move in zip(lines, moves):
        assert line["level"] in LEVELS
        assert line["line"] == move["move"]
        assert line["name"] == f"twinworm/{move['controller']}"
        end = move["start_time"] + move["ticks"] * 1e-3
        assert line["timestamp"]["sec"] + line["timestamp"]["nsec"] * 1e-9 == pytest.approx(end)
        assert f"final error {move['final_error']} counts" in line["message"]
        expected = 4 if move["fault"] else 3 if (move["limit_cycle"] or
                                                 move["settling_time"] is None) else 2
        assert line["level"] == expected


def test_kp_ratio_and_friction_level_follow_their_definitions(log):
    samples = log["messages"]["/twinworm/sample"]
    config = log["messages"]["/twinworm/config"][0]
    # The sample's angle: its counts at the configuration's encoder resolution.
    rad_per_count = config["rad_per_count"]
    first = {}
    for s in samples:
        start = first.setdefault(s["move"], s)
        kp0 = start["kp"] - start["delta_kp"]
        assert s["kp_ratio"] == pytest.approx(s["kp"] / kp0, rel=1e-12)
    # The nominal static friction of the control worm: its profile mean + Σ a·cos(k·θ − φ)
    # from the logged plant parameters, plus the preload drag.
    friction = config["plant"]["friction"]
    checked = 0
    for s in samples[:: 97]:
        if s["worm"] == "NO_WORM":
            assert s["friction_level"] is None
            continue
        profile = friction["worm_a" if s["worm"] == "A" else "worm_b"]["static_friction"]
        theta = s["counts"] * rad_per_count
        value = profile["mean"] + sum(h["amplitude"] * math.cos(h["order"] * theta - h["phase"])
                                      for h in profile["harmonics"])
        assert s["friction_level"] == pytest.approx(value + friction["preload_drag"], rel=1e-9)
        checked += 1
    assert checked > 10
