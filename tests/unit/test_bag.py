"""edl_ros.bag: rosbag2-layout MCAP written by us, read back by rosbags and mcap-ros2-support."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from edl_ros.bag import (
    BagReadError,
    BagWriter,
    MessageDefinitionError,
    QosSpec,
    message_definition,
    qos_yaml,
    read_messages,
    summary_topics,
    topics,
    type_hash,
)
from edl_ros.bag.schema import SEPARATOR, default_share_roots

with warnings.catch_warnings():  # its module docstring is a DeprecationWarning at import
    warnings.simplefilter("ignore", DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages

TS = get_typestore(Stores.ROS2_JAZZY)
SHARE = default_share_roots()[0]
T0 = 1_000_000_000_000  # sim time never starts at zero
pytestmark = pytest.mark.skipif(
    not (SHARE / "geometry_msgs" / "msg" / "PoseStamped.msg").is_file(),
    reason=f"standard .msg files not installed under {SHARE}",
)


def _msg_text(pkg: str, name: str) -> str:
    return (SHARE / pkg / "msg" / f"{name}.msg").read_text()


def _msg(msgtype: str, **fields):
    return TS.types[msgtype](**fields)


def _cdr(msgtype: str, **fields) -> bytes:
    return bytes(TS.serialize_cdr(_msg(msgtype, **fields), msgtype))


def _header(ns: int, frame: str = "mci"):
    stamp = _msg("builtin_interfaces/msg/Time", sec=ns // 10**9, nanosec=ns % 10**9)
    return _msg("std_msgs/msg/Header", stamp=stamp, frame_id=frame)


def _pose(x: float):
    return _msg(
        "geometry_msgs/msg/Pose",
        position=_msg("geometry_msgs/msg/Point", x=x, y=2.0, z=3.0),
        orientation=_msg("geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=0.0, w=1.0),
    )


def _write_sample(bag_dir: Path, n: int = 20, **kw) -> Path:
    with BagWriter(bag_dir, **kw) as w:
        w.add_topic("/edl/chatter", "std_msgs/msg/String", {"depth": 1})
        w.add_topic("/edl/pose", "geometry_msgs/PoseStamped", QosSpec("best_effort"))
        w.add_topic("/edl/poses", "geometry_msgs/msg/PoseArray", None)
        w.add_topic("/edl/imu", "sensor_msgs/msg/Imu", {"durability": "transient_local"})
        for i in range(n):
            t, h = T0 + i * 10_000_000, _header(T0 + i * 10_000_000)
            w.write("/edl/chatter", _cdr("std_msgs/msg/String", data=f"msg {i}"), t)
            pose = _cdr("geometry_msgs/msg/PoseStamped", header=h, pose=_pose(float(i)))
            w.write("/edl/pose", pose, t)
            poses = [_pose(float(i + k)) for k in range(3)]
            arr = _cdr("geometry_msgs/msg/PoseArray", header=h, poses=poses)
            w.write("/edl/poses", arr, t, publish_time_ns=t + 5)
            v = _msg("geometry_msgs/msg/Vector3", x=0.1 * i, y=0.0, z=-3.71)
            imu = _cdr(
                "sensor_msgs/msg/Imu", header=_header(t, "imu"), orientation=_pose(0.0).orientation,
                orientation_covariance=np.zeros(9), angular_velocity=v,
                angular_velocity_covariance=np.zeros(9), linear_acceleration=v,
                linear_acceleration_covariance=np.arange(9.0),
            )  # fmt: skip
            w.write("/edl/imu", imu, t)
    return bag_dir / f"{kw.get('run_name') or bag_dir.name}_0.mcap"


# -- schema ------------------------------------------------------------------------------
def test_schema_text_is_rosbag2_form():
    text = message_definition("geometry_msgs/msg/PoseStamped")
    expected = _msg_text("geometry_msgs", "PoseStamped")
    for pkg, name in [("geometry_msgs", "Pose"), ("geometry_msgs", "Point"),
                      ("geometry_msgs", "Quaternion"), ("std_msgs", "Header"),
                      ("builtin_interfaces", "Time")]:  # fmt: skip
        expected += f"\n{SEPARATOR}\nMSG: {pkg}/{name}\n" + _msg_text(pkg, name)
    assert text == expected
    assert len(SEPARATOR) == 80 and set(SEPARATOR) == {"="}
    assert message_definition("geometry_msgs/PoseStamped") == text  # short name accepted


def test_schema_nested_arrays_constants_header(tmp_path):
    pkg = tmp_path / "tpkg" / "msg"
    pkg.mkdir(parents=True)
    (pkg / "Foo.msg").write_text(
        "# file comment Fake/Type x\n"
        "uint8 MODE_A = 1\n"
        'string NAME="a b"\n'
        "Header header        # bare Header: no tpkg/Header -> std_msgs/Header\n"
        "Bar[3] fixed\n"
        "Bar[<=3] bounded  # [m] comment\n"
        "tpkg/Baz[] many\n"
        "string<=5 short_name\n"
        "geometry_msgs/Point p\n"
        "int32[] nums\n"
    )
    (pkg / "Bar.msg").write_text("Baz inner\nfloat64 x\n")
    (pkg / "Baz.msg").write_text("float64 y\n")
    text = message_definition("tpkg/msg/Foo", [tmp_path, SHARE])
    names = [line[5:] for line in text.splitlines() if line.startswith("MSG: ")]
    assert names == ["geometry_msgs/Point", "std_msgs/Header", "builtin_interfaces/Time",
                     "tpkg/Bar", "tpkg/Baz"]  # fmt: skip
    assert text.startswith((pkg / "Foo.msg").read_text() + f"\n{SEPARATOR}\nMSG: ")
    assert text.count(SEPARATOR) == 5


def test_schema_missing_type_is_a_clear_error(tmp_path):
    with pytest.raises(MessageDefinitionError) as e:
        message_definition("nosuch_msgs/msg/Thing", [tmp_path])
    assert "nosuch_msgs/msg/Thing" in str(e.value)
    assert str(tmp_path / "nosuch_msgs" / "msg" / "Thing.msg") in str(e.value)
    pkg = tmp_path / "tpkg" / "msg"
    pkg.mkdir(parents=True)
    (pkg / "Outer.msg").write_text("Missing inner\n")
    with pytest.raises(MessageDefinitionError, match=r"Missing \(needed by tpkg/msg/Outer\)"):
        message_definition("tpkg/msg/Outer", [tmp_path])
    with pytest.raises(MessageDefinitionError, match="not understood"):
        message_definition("not a type")


# -- writing and reading back ------------------------------------------------------------
def test_bag_reads_back_in_rosbags_and_mcap_ros2(tmp_path):
    bag = tmp_path / "run_a"
    mcap_path = _write_sample(bag, n=20)
    assert mcap_path.name == "run_a_0.mcap" and mcap_path.is_file()

    with AnyReader([bag]) as r:  # uses the schemas in the file, checks the RIHS01 hashes
        assert {c.topic: c.msgcount for c in r.connections} == {
            "/edl/chatter": 20, "/edl/pose": 20, "/edl/poses": 20, "/edl/imu": 20}  # fmt: skip
        got = [(c.topic, t, r.deserialize(raw, c.msgtype)) for c, t, raw in r.messages()]
        assert r.duration == 19 * 10_000_000 + 1 and r.start_time == T0
    assert len(got) == 80
    poses = [m for topic, _, m in got if topic == "/edl/poses"]
    assert [p.poses[2].position.x for p in poses] == [float(i + 2) for i in range(20)]
    imu = [m for topic, _, m in got if topic == "/edl/imu"][7]
    assert imu.header.frame_id == "imu" and imu.linear_acceleration_covariance[8] == 8.0

    seen = {}
    for m in read_ros2_messages(str(mcap_path)):
        seen.setdefault(m.channel.topic, []).append(m)
    assert {k: len(v) for k, v in seen.items()} == {k: 20 for k in seen} and len(seen) == 4
    assert seen["/edl/chatter"][3].ros_msg.data == "msg 3"
    ps = seen["/edl/pose"][5]
    assert ps.ros_msg.pose.position.x == 5.0 and ps.log_time_ns == T0 + 5 * 10_000_000
    assert ps.ros_msg.header.stamp.sec == (T0 + 5 * 10_000_000) // 10**9
    assert seen["/edl/poses"][0].publish_time_ns == T0 + 5
    assert seen["/edl/imu"][2].ros_msg.angular_velocity.x == pytest.approx(0.2)

    ours = list(read_messages(bag, topics=["/edl/pose"]))
    assert [m.msg.pose.position.x for m in ours] == [float(i) for i in range(20)]
    assert ours[0].msg_type == "geometry_msgs/msg/PoseStamped"
    assert {k: v.count for k, v in topics(bag).items()} == {k: 20 for k in seen}


def test_mcap_records_match_rosbag2(tmp_path):
    mcap_path = _write_sample(tmp_path / "run_b", n=3)
    with open(mcap_path, "rb") as f:
        r = make_reader(f)
        header = r.get_header()
        summary = r.get_summary()
        meta = list(r.iter_metadata())
    assert header.profile == "ros2" and header.library.startswith("edl_ros.bag")
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == {"std_msgs/msg/String", "geometry_msgs/msg/PoseStamped",
                            "geometry_msgs/msg/PoseArray", "sensor_msgs/msg/Imu"}  # fmt: skip
    assert {s.encoding for s in schemas.values()} == {"ros2msg"}
    assert schemas["sensor_msgs/msg/Imu"].data.decode() == message_definition("sensor_msgs/Imu")
    chans = {c.topic: c for c in summary.channels.values()}
    assert {c.message_encoding for c in chans.values()} == {"cdr"}
    pose = chans["/edl/pose"].metadata
    assert pose["topic_type_hash"] == type_hash("geometry_msgs/msg/PoseStamped")
    assert pose["topic_type_hash"].startswith("RIHS01_")
    assert pose["offered_qos_profiles"] == qos_yaml({"reliability": "best_effort"})
    (qos,) = yaml.safe_load(chans["/edl/imu"].metadata["offered_qos_profiles"])
    assert qos["durability"] == "transient_local" and qos["reliability"] == "reliable"
    assert qos["history"] == "keep_last" and qos["depth"] == 10
    assert qos["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert [m.name for m in meta] == ["rosbag2", "rosbag2"]  # at open and at close
    final = yaml.safe_load(meta[-1].metadata["serialized_metadata"])
    assert final["message_count"] == 12 and final["version"] == 9


def test_metadata_yaml(tmp_path):
    bag = tmp_path / "run_c"
    _write_sample(bag, n=4, run_name="phx", custom_data={"case": "nominal"})
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert list(info) == [
        "version", "storage_identifier", "duration", "starting_time", "message_count",
        "topics_with_message_count", "compression_format", "compression_mode",
        "relative_file_paths", "files", "custom_data", "ros_distro"]  # fmt: skip
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["duration"] == {"nanoseconds": 30_000_000}
    assert info["starting_time"] == {"nanoseconds_since_epoch": T0}
    assert info["message_count"] == 16 and info["ros_distro"]
    assert info["relative_file_paths"] == ["phx_0.mcap"]
    (f,) = info["files"]
    assert f == {"path": "phx_0.mcap", "starting_time": info["starting_time"],
                 "duration": info["duration"], "message_count": 16}  # fmt: skip
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    assert info["custom_data"] == {"case": "nominal"}
    t = {x["topic_metadata"]["name"]: x for x in info["topics_with_message_count"]}
    chatter = t["/edl/chatter"]
    assert chatter["message_count"] == 4
    assert chatter["topic_metadata"]["type"] == "std_msgs/msg/String"
    assert chatter["topic_metadata"]["serialization_format"] == "cdr"
    assert chatter["topic_metadata"]["type_description_hash"].startswith("RIHS01_")
    (qos,) = chatter["topic_metadata"]["offered_qos_profiles"]  # v9: a list, not a string
    assert (qos["depth"], qos["liveliness"]) == (1, "automatic")


def test_writer_rules(tmp_path):
    w = BagWriter(tmp_path / "run_d")
    w.add_topic("/a", "std_msgs/String")
    data = _cdr("std_msgs/msg/String", data="x")
    with pytest.raises(ValueError, match="> 0"):
        w.write("/a", data, 0)
    w.write("/a", data, T0)
    with pytest.raises(ValueError, match="goes back"):
        w.write("/a", data, T0 - 1)
    with pytest.raises(KeyError, match="add_topic"):
        w.write("/b", data, T0)
    with pytest.raises(ValueError, match="already added"):
        w.add_topic("/a", "std_msgs/msg/Int32")
    with pytest.raises(ValueError, match="reliability"):
        w.add_topic("/c", "std_msgs/msg/String", {"reliability": "sometimes"})
    w.close()
    w.close()  # twice is fine
    with pytest.raises(RuntimeError, match="closed"):
        w.write("/a", data, T0 + 1)
    with pytest.raises(FileExistsError):
        BagWriter(tmp_path / "run_d")
    assert len(list(read_messages(tmp_path / "run_d"))) == 1
    w = BagWriter(tmp_path / "run_e")  # a failed add_topic leaves a readable bag
    with pytest.raises(MessageDefinitionError):
        w.add_topic("/x", "nosuch_msgs/msg/Thing")
    w.close()
    assert topics(tmp_path / "run_e") == {}


def test_qos_from_rclpy_like_object():
    class Enum:
        def __init__(self, name):
            self.name = name

    class Profile:
        reliability, durability = Enum("BEST_EFFORT"), Enum("TRANSIENT_LOCAL")
        history, depth = Enum("KEEP_ALL"), 0

    assert QosSpec.coerce(Profile()) == QosSpec("best_effort", "transient_local", "keep_all", 0)


# -- damaged files -----------------------------------------------------------------------
def _damaged_copy(src: Path, dst_dir: Path, fraction: float = 1.0, zero_at: int = 0) -> Path:
    dst_dir.mkdir()
    data = bytearray(src.read_bytes()[: int(src.stat().st_size * fraction)])
    if zero_at:
        data[zero_at : zero_at + 64] = bytes(64)
    (dst_dir / src.name).write_bytes(bytes(data))
    return dst_dir / src.name


def test_truncated_file_tolerant_and_strict(tmp_path):
    full = _write_sample(tmp_path / "run_e", n=100, chunk_size=4096)
    everything = [(m.topic, m.log_time_ns, m.data) for m in read_messages(full)]
    cut = _damaged_copy(full, tmp_path / "cut", 0.5)
    with pytest.raises(BagReadError) as e:
        next(iter(read_messages(cut)))
    assert str(cut) in str(e.value) and "footer" in str(e.value)
    with pytest.raises(BagReadError, match=str(cut)):
        topics(cut)
    with pytest.warns(UserWarning, match="damaged"):
        part = [(m.topic, m.log_time_ns, m.data) for m in read_messages(cut, tolerant=True)]
    assert 0 < len(part) < len(everything) and part == everything[: len(part)]
    with pytest.warns(UserWarning):
        assert sum(t.count for t in topics(cut, tolerant=True).values()) == len(part)


def test_unfinished_file_of_a_killed_writer(tmp_path):
    w = BagWriter(tmp_path / "run_f", chunk_size=2048)
    w.add_topic("/a", "std_msgs/msg/String")
    for i in range(200):
        w.write("/a", _cdr("std_msgs/msg/String", data=f"{i:04d}" * 8), T0 + i)
    snapshot = _damaged_copy(w.path, tmp_path / "snap")  # as a SIGKILL would leave it
    with pytest.raises(BagReadError, match="unfinished"):
        list(read_messages(snapshot))
    with pytest.warns(UserWarning, match="before the footer"):
        got = [m.msg.data for m in read_messages(snapshot, tolerant=True)]
    assert 100 < len(got) < 200 and got == [f"{i:04d}" * 8 for i in range(len(got))]
    w.close()


@pytest.mark.parametrize("compression", [None, "zstd"])
def test_corrupt_chunk(tmp_path, compression):
    full = _write_sample(tmp_path / "run_g", n=60, chunk_size=4096, compression=compression)
    # zero 64 bytes amid the chunk records (past the first one's start, before the last's)
    with open(full, "rb") as f:
        offsets = [ci.chunk_start_offset for ci in make_reader(f).get_summary().chunk_indexes]
    bad = _damaged_copy(full, tmp_path / "bad", zero_at=(offsets[0] + offsets[-1]) // 2 + 40)
    with pytest.raises(BagReadError, match=str(bad)):
        list(read_messages(bad))
    with pytest.warns(UserWarning):
        assert 0 < len(list(read_messages(bad, tolerant=True))) < 240
    with pytest.raises(BagReadError, match="no such"):
        list(read_messages(tmp_path / "nope"))


def test_the_summary_lists_a_finished_file_s_topics_and_nothing_of_an_unfinished_one(tmp_path):
    """summary_topics reads a finished file's summary section (not its messages): the same
    topics a full read counts; an unfinished or truncated file has none to read (None: the
    caller must read it through)."""
    full = _write_sample(tmp_path / "run_s", n=50, chunk_size=4096)
    assert summary_topics(full) == set(topics(full)) == {
        "/edl/chatter", "/edl/pose", "/edl/poses", "/edl/imu"
    }  # fmt: skip
    assert summary_topics(tmp_path / "run_s") == set(topics(full))  # the bag directory
    assert summary_topics(_damaged_copy(full, tmp_path / "cut", 0.5)) is None
    w = BagWriter(tmp_path / "run_u", chunk_size=2048)
    w.add_topic("/a", "std_msgs/msg/String")
    for i in range(200):
        w.write("/a", _cdr("std_msgs/msg/String", data=f"{i:04d}" * 8), T0 + i)
    assert summary_topics(_damaged_copy(w.path, tmp_path / "snap")) is None
    w.close()
    assert summary_topics(w.path) == {"/a"}


# -- the project's own messages ----------------------------------------------------------
def _edl_share() -> Path | None:
    for root in (SHARE, Path(__file__).resolve().parents[2] / ".venv" / "share"):
        if (root / "edl_msgs" / "msg" / "MultiBodyState.msg").is_file():
            return root
    return None


@pytest.mark.skipif(_edl_share() is None, reason="edl_msgs not installed (run scripts/setup.sh)")
def test_edl_multibody_state_schema(tmp_path):
    from mcap_ros2._dynamic import serialize_dynamic

    root = _edl_share()
    roots = [root, SHARE] if root != SHARE else [SHARE]
    text = message_definition("edl_msgs/msg/MultiBodyState", roots)
    names = [line[5:] for line in text.splitlines() if line.startswith("MSG: ")]
    assert len(names) == len(set(names))
    assert {"edl_msgs/BodyState", "edl_msgs/LineState", "std_msgs/Header",
            "builtin_interfaces/Time", "geometry_msgs/Vector3"} <= set(names)  # fmt: skip
    enc = serialize_dynamic("edl_msgs/msg/MultiBodyState", text)["edl_msgs/msg/MultiBodyState"]
    header = {"stamp": {"sec": 1000, "nanosec": 5}, "frame_id": "mci"}
    msg = {"header": header, "cycle": 7, "t": 0.07, "configuration": "entry",
           "bodies": [{"name": "capsule", "dof": 6}]}  # fmt: skip
    with BagWriter(tmp_path / "run_h", share_roots=roots) as w:
        w.add_topic("/edl/truth", "edl_msgs/msg/MultiBodyState")
        w.write("/edl/truth", enc(msg), T0)
    with AnyReader([tmp_path / "run_h"]) as r:  # hash check: our text == installed definition
        ((c, _, raw),) = list(r.messages())
        got = r.deserialize(raw, c.msgtype)
    assert (got.cycle, got.bodies[0].name) == (7, "capsule")
    (m,) = list(read_messages(tmp_path / "run_h"))
    assert m.msg.bodies[0].dof == 6 and m.msg.header.stamp.nanosec == 5


# -- recorder timing (the rest of the recorder needs DDS: integration tests) ----------------
def test_recorder_log_clock():
    rec = pytest.importorskip("edl_ros.recorder", reason="rclpy not installed")
    clock = rec.LogClock()
    s = _cdr("std_msgs/msg/String", data="x")
    assert clock.log_time("/s", "std_msgs/msg/String", s) == 0  # no time known yet
    stamped = _cdr("geometry_msgs/msg/PoseStamped", header=_header(T0 + 7), pose=_pose(0.0))
    assert clock.log_time("/p", "geometry_msgs/msg/PoseStamped", stamped) == T0 + 7
    clock.on_clock(T0)
    assert clock.log_time("/s", "std_msgs/msg/String", s) == T0
    early = _cdr("geometry_msgs/msg/PoseStamped", header=_header(T0 + 1), pose=_pose(0.0))
    assert clock.log_time("/p", "geometry_msgs/msg/PoseStamped", early) == T0 + 7  # monotonic
    unstamped = _cdr("geometry_msgs/msg/PoseStamped", header=_header(0), pose=_pose(0.0))
    assert clock.log_time("/q", "geometry_msgs/msg/PoseStamped", unstamped) == T0
    assert rec.load_topic_list([("/a", "std_msgs/String", None)])[0][1] == "std_msgs/msg/String"
