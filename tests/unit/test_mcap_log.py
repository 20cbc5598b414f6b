"""Round trips and failure modes of the MCAP run log (no MuJoCo)."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Log_pb2 import Log
from mcap.reader import make_reader

from walker.errors import LogError
from walker.logs.reader import read_log
from walker.logs.scene import MARKER_IDS, marker_entities, robot_entities
from walker.logs.schemas import (
    TOPIC_EVENTS,
    TOPIC_JOINTS,
    TOPIC_LOG,
    TOPIC_MARKERS,
    TOPIC_ROBOT,
    TOPIC_STATE,
    TOPIC_TF,
)
from walker.logs.writer import McapLogWriter

SOLE_SIZE_M = (0.24, 0.14)
METADATA = {
    "scenario": "[walk]\nsteps = 4\nsingle_support_s = 0.8\n",
    "version": "0.1.0",
    "model_sha256": "ab" * 32,
    "sole_size_m": json.dumps(list(SOLE_SIZE_M)),
}


def fake_state(i: int, dt_s: float = 0.005) -> dict:
    """A plausible state record with exactly representable-in-JSON values."""
    t = i * dt_s
    x = 0.1 * t
    left_down = (i // 40) % 2 == 0
    return {
        "t": t,
        "com": [x, 0.01 * math.sin(t), 0.8],
        "com_planned": [x + 0.001, 0.0, 0.8],
        "zmp_reference": [x, 0.05],
        "zmp_planned": [x, 0.04],
        "zmp_measured": [x + 0.002, 0.04] if i % 50 else None,
        "zmp_ft": [x + 0.003, 0.041] if i % 50 else None,
        "support": "left" if left_down else "double",
        "contact": {"left": True, "right": not left_down},
        "feet": {
            "left": {"pos": [x, 0.1, 0.0], "yaw": 0.0},
            "right": {"pos": [x, -0.1, 0.0], "yaw": 0.01},
        },
        "dcm_error": [0.001 * i, -0.0005 * i],
    }


def as_logged(state: dict) -> dict:
    """A state as the writer logs it: a ZMP without a value left out, and its flag."""
    out = dict(state)
    for key, flag in (("zmp_measured", "has_zmp_measured"), ("zmp_ft", "has_zmp_ft")):
        if out.get(key) is None:
            out.pop(key, None)
        out[flag] = key in out
    return out


def write_log(path: Path, n: int = 300) -> list[dict]:
    states = [fake_state(i) for i in range(n)]
    with McapLogWriter(path, METADATA) as log:
        log.event(0.0, "start", "synthetic")
        log.footsteps(
            0.0,
            [{"side": "right", "x": 0.1, "y": -0.1, "yaw": 0.0, "t_touchdown": 0.8}],
            solve_ms=1.5,
        )
        for state in states:
            log.state(state)
            log.joints(state["t"], ["hip", "knee"], [0.1, -0.2], [0.1, -0.25], [3.0, -4.0])
            log.transforms(state["t"], [("world", "pelvis", [0, 0, 0.8], [1, 0, 0, 0])])
        log.event(states[-1]["t"], "end", "time limit")
    return [as_logged(s) for s in states]


def test_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    states = write_log(path)
    log = read_log(path)
    assert not log.truncated
    assert log.states == states
    assert "zmp_measured" not in log.states[0] and log.states[0]["has_zmp_measured"] is False
    assert log.metadata == METADATA
    assert [e["kind"] for e in log.events] == ["start", "end"]
    assert log.footsteps[0]["steps"][0]["t_touchdown"] == 0.8
    assert log.footsteps[0]["solve_ms"] == 1.5
    assert len(log.joints) == len(states)
    assert log.joints[1]["q_ref"] == [0.1, -0.25]
    assert log.joints[1]["names"] == ["hip", "knee"]
    assert log.sole_size_m == SOLE_SIZE_M


def test_log_time_is_sim_time(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    write_log(path, n=10)
    with open(path, "rb") as stream:
        times = [m.log_time for _, c, m in make_reader(stream).iter_messages(topics=[TOPIC_STATE])]
    assert times == [round(i * 0.005 * 1e9) for i in range(10)]


def test_numpy_and_nan_values_are_logged(tmp_path: Path) -> None:
    import numpy as np

    path = tmp_path / "run.mcap"
    state = fake_state(1)
    state["com"] = np.array([0.1, 0.2, 0.8])
    state["dcm_error"] = [float("nan"), np.float64(0.5)]
    with McapLogWriter(path, METADATA) as log:
        log.state(state)
    read = read_log(path).states[0]
    assert read["com"] == [0.1, 0.2, 0.8]
    assert read["dcm_error"] == [None, 0.5]


def test_state_without_required_field_is_refused(tmp_path: Path) -> None:
    state = fake_state(0)
    del state["feet"]
    with McapLogWriter(tmp_path / "run.mcap", METADATA) as log, pytest.raises(ValueError):
        log.state(state)


def test_state_field_the_schema_lacks_is_refused(tmp_path: Path) -> None:
    state = {**fake_state(1), "surprise": 1.0}
    with (
        McapLogWriter(tmp_path / "run.mcap", METADATA) as log,
        pytest.raises(ValueError, match="surprise"),
    ):
        log.state(state)


def test_joints_are_keyed_by_name_in_the_file(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with McapLogWriter(path, METADATA) as log:
        log.state(fake_state(0))
        log.joints(0.0, ["hip", "knee"], [0.1, -0.2], [0.1, -0.25], [3.0, -4.0])
        with pytest.raises(ValueError, match="names changed"):
            log.joints(0.005, ["knee", "hip"], [0, 0], [0, 0], [0, 0])
    with open(path, "rb") as stream:
        ((schema, _, message),) = make_reader(stream).iter_messages(topics=[TOPIC_JOINTS])
    data = json.loads(message.data)
    assert data["q"] == {"hip": 0.1, "knee": -0.2}
    assert data["tau"] == {"hip": 3.0, "knee": -4.0}
    assert set(json.loads(schema.data)["properties"]["q"]["properties"]) == {"hip", "knee"}
    assert read_log(path).joints[0]["q"] == [0.1, -0.2]


def test_old_logs_with_joint_lists_and_null_zmp_still_read(tmp_path: Path) -> None:
    """Logs written before the Foxglove fixes: joint lists and ``null`` ZMPs."""
    from mcap.writer import Writer

    path = tmp_path / "old.mcap"
    state = fake_state(0)  # zmp_measured is None (i % 50 == 0)
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start()
        schema_id = writer.register_schema("walker.State", "jsonschema", b"{}")
        state_channel = writer.register_channel(TOPIC_STATE, "json", schema_id)
        joints_channel = writer.register_channel(TOPIC_JOINTS, "json", schema_id)
        writer.add_message(state_channel, 0, json.dumps(state).encode(), 0)
        joints = {"t": 0.0, "names": ["hip"], "q": [0.5], "q_ref": [0.4], "tau": [1.0]}
        writer.add_message(joints_channel, 0, json.dumps(joints).encode(), 0)
        writer.add_metadata("walker", METADATA)
        writer.finish()
    log = read_log(path)
    assert log.states[0]["zmp_measured"] is None
    assert log.joints == [joints]
    from walker.metrics import StateSeries

    series = StateSeries.from_log(log.states)
    assert math.isnan(series.zmp_measured_xy[0, 0])


def test_log_time_never_runs_backwards(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with McapLogWriter(path, METADATA) as log:
        log.state(fake_state(10))
        log.event(0.0, "end", "stamped before the last state")
    with open(path, "rb") as stream:
        times = [m.log_time for _, _, m in make_reader(stream).iter_messages(log_time_order=False)]
    assert times == sorted(times) and times[-1] == round(10 * 0.005 * 1e9)


def test_events_are_foxglove_log_lines(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with McapLogWriter(path, METADATA) as log:
        log.state(fake_state(0))
        log.event(1.5, "fall", "pelvis below 0.4 m")
        log.event(1.5, "end", "fall")
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        lines = [Log.FromString(m.data) for _, _, m in reader.iter_messages(topics=[TOPIC_LOG])]
    assert [line.name for line in lines] == ["walker.fall", "walker.end"]
    assert lines[0].level == Log.Level.ERROR and lines[1].level == Log.Level.INFO
    assert lines[0].message == "fall: pelvis below 0.4 m"
    assert lines[0].timestamp.ToNanoseconds() == 1_500_000_000
    assert [e["kind"] for e in read_log(path).events] == ["fall", "end"]


def test_foxglove_schema_names(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with McapLogWriter(path, METADATA) as log:
        log.state(fake_state(0))
        log.transforms(0.0, [("world", "pelvis", [0, 0, 0.8], [0.5, 0.5, 0.5, 0.5])])
        log.robot(0.0, robot_entities([]))
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    by_topic = {c.topic: c for c in summary.channels.values()}
    names = {t: summary.schemas[c.schema_id].name for t, c in by_topic.items()}
    assert names[TOPIC_TF] == "foxglove.FrameTransforms"
    assert names[TOPIC_ROBOT] == names[TOPIC_MARKERS] == "foxglove.SceneUpdate"
    assert names[TOPIC_LOG] == "foxglove.Log"
    for topic in (TOPIC_TF, TOPIC_ROBOT, TOPIC_MARKERS, TOPIC_LOG):
        assert by_topic[topic].message_encoding == "protobuf"
        assert summary.schemas[by_topic[topic].schema_id].encoding == "protobuf"
    for topic in (TOPIC_STATE, TOPIC_EVENTS):
        assert by_topic[topic].message_encoding == "json"
        assert summary.schemas[by_topic[topic].schema_id].encoding == "jsonschema"
    state_schema = json.loads(summary.schemas[by_topic[TOPIC_STATE].schema_id].data)
    assert {"t", "com", "has_zmp_measured", "feet", "contact"} <= set(state_schema["required"])
    assert "zmp_measured" not in state_schema["required"]


def test_transform_quaternion_is_xyzw(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with McapLogWriter(path, METADATA) as log:
        log.state(fake_state(0))
        log.transforms(1.25, [("world", "pelvis", [1, 2, 3], [0.1, 0.2, 0.3, 0.4])])
    with open(path, "rb") as stream:
        ((_, _, message),) = make_reader(stream).iter_messages(topics=[TOPIC_TF])
    (tf,) = FrameTransforms.FromString(message.data).transforms
    assert (tf.timestamp.seconds, tf.timestamp.nanos) == (1, 250_000_000)
    r = tf.rotation
    assert (r.x, r.y, r.z, r.w) == pytest.approx((0.2, 0.3, 0.4, 0.1))
    assert (tf.translation.x, tf.translation.y, tf.translation.z) == (1.0, 2.0, 3.0)
    assert (tf.parent_frame_id, tf.child_frame_id) == ("world", "pelvis")


def test_robot_entities_follow_foxglove_fields() -> None:
    geoms = [
        {"body_name": "pelvis", "type": "box", "size": [0.1, 0.2, 0.05],
         "pos": [0, 0, 0], "quat_wxyz": [1, 0, 0, 0], "rgba": [1, 0, 0, 1]},
        {"body_name": "pelvis", "type": "sphere", "size": [0.03, 0, 0],
         "pos": [0, 0, 0.1], "quat_wxyz": [1, 0, 0, 0], "rgba": [0, 1, 0, 1]},
        {"body_name": "shin", "type": "capsule", "size": [0.04, 0.2, 0],
         "pos": [0, 0, -0.2], "quat_wxyz": [1, 0, 0, 0], "rgba": [0, 0, 1, 1]},
        {"body_name": "shin", "type": "mesh", "size": [1, 1, 1],
         "pos": [0, 0, 0], "quat_wxyz": [1, 0, 0, 0], "rgba": [0, 0, 1, 1]},
    ]  # fmt: skip
    pelvis, shin = robot_entities(geoms, t=2.0)
    assert pelvis.frame_id == "pelvis" and pelvis.frame_locked is True
    assert pelvis.id == "robot/pelvis" and pelvis.timestamp.seconds == 2
    assert pelvis.lifetime.seconds == 0 and pelvis.lifetime.nanos == 0  # forever
    size = pelvis.cubes[0].size
    assert (size.x, size.y, size.z) == pytest.approx((0.2, 0.4, 0.1))
    q = pelvis.cubes[0].pose.orientation
    assert (q.x, q.y, q.z, q.w) == (0, 0, 0, 1)
    size = pelvis.spheres[0].size
    assert (size.x, size.y, size.z) == pytest.approx((0.06, 0.06, 0.06))
    (cylinder,) = shin.cylinders
    assert (cylinder.size.x, cylinder.size.y, cylinder.size.z) == pytest.approx((0.08, 0.08, 0.4))
    assert cylinder.bottom_scale == cylinder.top_scale == 1.0
    caps_z = sorted(s.pose.position.z for s in shin.spheres)
    assert caps_z == pytest.approx([-0.4, 0.0])
    c = cylinder.color
    assert (c.r, c.g, c.b, c.a) == (0.0, 0.0, 1.0, 1.0)


def test_marker_entities() -> None:
    steps = [{"side": "left", "x": 0.2, "y": 0.1, "yaw": math.pi / 2, "t_touchdown": 1.0}]
    polygon = [(0.0, 0.0), (0.2, 0.0), (0.2, 0.1), (0.0, 0.1)]
    entities = marker_entities(
        2.5, steps, [0.1, 0.01], [0.1, 0.0], [0.1, 0.0, 0.8], polygon, SOLE_SIZE_M
    )
    assert tuple(e.id for e in entities) == MARKER_IDS
    by_id = {e.id: e for e in entities}
    assert {e.frame_id for e in entities} == {"world"}
    footsteps = by_id["footsteps"]
    assert (footsteps.timestamp.seconds, footsteps.timestamp.nanos) == (2, 500_000_000)
    cube = footsteps.cubes[0]
    assert cube.size.x == pytest.approx(0.24) and cube.size.y == pytest.approx(0.14)
    q = cube.pose.orientation
    assert (q.w, q.z) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)))
    assert by_id["com"].spheres[0].pose.position.z == pytest.approx(0.8)
    assert by_id["zmp_planned"].spheres[0].pose.position.y == pytest.approx(0.01)
    (loop,) = by_id["support"].lines
    assert loop.type == LinePrimitive.Type.LINE_LOOP and len(loop.points) == 4
    empty = {e.id: e for e in marker_entities(0.0, [], None, None, None, [], SOLE_SIZE_M)}
    assert not empty["zmp_measured"].spheres and not empty["support"].lines


def test_close_twice_and_write_after_close(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    log = McapLogWriter(path, METADATA)
    log.state(fake_state(0))
    log.close()
    log.close()
    log.state(fake_state(1))  # ignored, not an error
    assert log.closed
    assert len(read_log(path).states) == 1


def test_close_after_exception_finishes_file(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with pytest.raises(RuntimeError), McapLogWriter(path, METADATA) as log:
        log.state(fake_state(0))
        raise RuntimeError("controller blew up")
    assert not read_log(path).truncated


def test_truncated_log_keeps_earlier_states(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    states = write_log(path, n=3000)  # several chunks
    size = path.stat().st_size
    with open(path, "r+b") as stream:
        stream.truncate(size - 600)
    log = read_log(path)
    assert log.truncated
    assert log.metadata == METADATA
    assert 0 < len(log.states) <= len(states)
    assert log.states == states[: len(log.states)]


def test_log_cut_inside_a_chunk_keeps_earlier_chunks(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    states = write_log(path, n=3000)
    with open(path, "r+b") as stream:
        stream.truncate(path.stat().st_size // 2)
    log = read_log(path)
    assert log.truncated
    assert 0 < len(log.states) < len(states)
    assert log.states == states[: len(log.states)]


def test_log_cut_before_any_state_raises(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    write_log(path, n=10)
    with open(path, "r+b") as stream:
        stream.truncate(40)
    with pytest.raises(LogError, match=r"run\.mcap"):
        read_log(path)


def test_not_mcap_raises(tmp_path: Path) -> None:
    path = tmp_path / "notes.mcap"
    path.write_text("hello, this is not a log\n")
    with pytest.raises(LogError, match="not an MCAP file"):
        read_log(path)


def test_missing_file_raises(tmp_path: Path) -> None:
    with pytest.raises(LogError, match="no such log file"):
        read_log(tmp_path / "absent.mcap")


def test_log_without_state_channel_raises(tmp_path: Path) -> None:
    from mcap.writer import Writer

    path = tmp_path / "other.mcap"
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start()
        schema_id = writer.register_schema("x", "jsonschema", b"{}")
        channel_id = writer.register_channel("/other", "json", schema_id)
        writer.add_message(channel_id, 0, b"{}", 0)
        writer.finish()
    with pytest.raises(LogError, match="/walker/state"):
        read_log(path)


def test_missing_directory_raises(tmp_path: Path) -> None:
    path = tmp_path / "no" / "such" / "dir" / "run.mcap"
    with pytest.raises(LogError, match="does not exist") as info:
        McapLogWriter(path, METADATA)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_unwritable_directory_raises(tmp_path: Path) -> None:
    directory = tmp_path / "ro"
    directory.mkdir()
    directory.chmod(0o500)
    try:
        with pytest.raises(LogError, match="cannot write log"):
            McapLogWriter(directory / "run.mcap", METADATA)
    finally:
        directory.chmod(0o700)


def test_directory_as_path_raises(tmp_path: Path) -> None:
    # Works as root too: a directory cannot be opened for writing.
    with pytest.raises(LogError, match="cannot write log"):
        McapLogWriter(tmp_path, METADATA)


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux /proc")
def test_unwritable_directory_raises_even_as_root() -> None:
    with pytest.raises(LogError, match="cannot write log"):
        McapLogWriter("/proc/walker-test-run.mcap", METADATA)
