"""A run's MCAP log read by the independent `mcap` package, with CRC validation."""

import csv
import json

from mcap.reader import make_reader

import quadsim

SHORT = """
[simulation]
duration = 1.0
log_rate_hz = 50.0
[output]
name = "short"
"""


def test_mcap_log_has_foxglove_schemas_ordered_times_and_matches_the_csv(tmp_path):
    metrics = quadsim.run(tmp_path, SHORT)
    assert metrics["status"] == {"status": "completed"}
    assert metrics["simulated_time"] == 1.0
    with open(tmp_path / "short.mcap", "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        schemas = {s.name for s in summary.schemas.values()}
        assert {"foxglove.FrameTransforms", "foxglove.SceneUpdate", "foxglove.PoseInFrame", "quadsim.State", "quadsim.Control", "quadsim.Aero"} <= schemas
        topics = {c.topic: c for c in summary.channels.values()}
        assert set(topics) == {"/tf", "/scene", "/reference", "/state", "/control", "/aero"}
        counts = summary.statistics.channel_message_counts
        samples = 51  # 0..1 s at 50 Hz
        assert counts[topics["/state"].id] == samples
        assert counts[topics["/tf"].id] == samples  # one FrameTransforms per sample
        # Chunks are zstd-compressed (the reader above decompressed and CRC-checked them).
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        assert counts[topics["/scene"].id] == 1
        last = -1
        state = []
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert message.log_time >= last
            last = message.log_time
            if channel.topic == "/state":
                state.append(json.loads(message.data))
            if channel.topic == "/tf":
                # Every frame of the elastic vehicle in each message.
                assert len(json.loads(message.data)["transforms"]) == 29
        attachments = list(reader.iter_attachments())
        assert [a.name for a in attachments] == ["scenario.toml"]
        assert b"[vehicle]" in attachments[0].data
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        assert meta["parameters"]["aero.model"] == "complete"
        # What produced the log: the package and its numerics' version.
        assert meta["parameters"]["quadsim.version"] == quadsim.__version__
        assert int(meta["parameters"]["quadsim.numerics"]) == quadsim.NUMERICS_VERSION >= 1
        assert json.loads(meta["metrics"]["simulated_time"]) == 1.0
    with open(tmp_path / "short.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == samples
    # The same number, written by two writers: the CSV exact, the MCAP log to its nine
    # significant digits (a log for looking at), times exact in both.
    x_csv, x_mcap = float(rows[37]["x_m"]), state[37]["position"]["x"]
    assert abs(x_mcap - x_csv) <= 5e-9 * abs(x_csv)
    assert len(f"{x_mcap:e}".split("e")[0].replace("-", "").replace(".", "").rstrip("0")) <= 9
    assert float(rows[37]["t_s"]) == state[37]["t"]


def test_a_bad_scenario_key_is_a_scenario_error():
    import pytest

    with pytest.raises(quadsim.ScenarioError, match="unknown field `durations`"):
        quadsim.run("/tmp", "[simulation]\ndurations = 1\n")
