"""The ``ros2`` log format read by ROS 2 tooling that forcectl did not write:
``rosbags`` opens the file as a ROS 2 bag and deserializes every message from
the schemas in the file, ``mcap-ros2-support``'s decoder does too, and both
give back, message by message, the values forcectl wrote. A writer killed
mid-run leaves a file both read up to its last complete chunk."""

from __future__ import annotations

import math
import pathlib
import signal
import subprocess
import sys
from typing import Any, Dict, Iterator, List, Tuple

import numpy as np
import pytest
from mcap.exceptions import EndOfFile
from mcap.reader import NonSeekingReader, make_reader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader as BagReader
from rosbags.rosbag2.errors import ReaderError
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

import forcectl

TESTS = pathlib.Path(__file__).resolve().parent
N = 60
PERIOD_NS = 8_000_000
JOINTS = [f"joint_{i}" for i in range(1, 7)]


def _vals(k: int, salt: float, n: int) -> List[float]:
    """``n`` values with full mantissas that differ per sample and field."""
    return [math.sin((k + 1) * 0.37 + i * 1.3 + salt) * 10.0 ** (i - 1) for i in range(n)]


def sample(k: int) -> Dict[str, Any]:
    """The ``k``-th sample of every channel (and an event every 10th)."""
    n = 1 + k % 6
    measured = _vals(k, 0.1, n)
    if k == 5:
        measured[0] = math.nan  # a faulty reading stays NaN in CDR
    q = _vals(k, 0.4, 4)
    norm = math.sqrt(sum(c * c for c in q))
    motor = 6 if k % 2 == 0 else 0
    nc = k % 7
    s: Dict[str, Any] = {
        "t": 17 + k * PERIOD_NS + (3 * 10**9 if k > N // 2 else 0),
        "force": dict(
            measured=measured,
            reference=_vals(k, 0.2, n),
            conditioned=_vals(k, 0.3, n),
            sensor_fault=k % 7 == 3,
        ),
        "pose": dict(
            position=_vals(k, 0.5, 3),
            orientation=[c / norm for c in q],
            setpoint=_vals(k, 0.6, 3),
            commanded=_vals(k, 0.7, 3),
        ),
        "joints": dict(
            q=_vals(k, 0.8, 6),
            q_d=_vals(k, 0.9, 6),
            theta=_vals(k, 1.0, motor),
            dq=_vals(k, 1.1, 6),
            dtheta=_vals(k, 1.2, motor),
        ),
        "controller": dict(
            u=_vals(k, 1.3, nc),
            force_error=_vals(k, 1.4, nc),
            k_se=[350.0 + 100 * v for v in _vals(k, 1.5, nc)],
            k_se_cov=[v * v for v in _vals(k, 1.6, nc)],
            k_f=_vals(k, 1.7, nc),
            forgetting_factor=0.95 + 1e-4 * k,
            estimator_updating=k % 3 != 0,
            guard_fault=k % 11 == 5,
            sensor_fault=k % 13 == 6,
        ),
        "event": None,
    }
    if k % 10 == 0:
        kind = ["phase", "message", "fault"][(k // 10) % 3]
        s["event"] = (kind, f"event {k}: déjà vu \"µm\"" if kind != "phase" else "contact")
    return s


def write(log: forcectl.LogWriter, ks: range) -> None:
    for k in ks:
        s = sample(k)
        t = s["t"]
        log.write_force(t, **s["force"])
        log.write_pose(t, **s["pose"])
        log.write_joints(t, **s["joints"])
        log.write_controller(t, **s["controller"])
        if s["event"] is not None:
            log.write_event(t, *s["event"])


def expected_messages(ks: range) -> Iterator[Tuple[str, int, Dict[str, Any]]]:
    """What a ROS 2 reader must find, topic by topic, in write order: the
    standard messages' fields, frames and stamps."""

    def wrench(axes: List[float]) -> List[float]:
        return axes + [0.0] * (6 - len(axes))

    for k in ks:
        s = sample(k)
        t, f, p, j, c = s["t"], s["force"], s["pose"], s["joints"], s["controller"]
        yield "/force/measured", t, dict(frame="tool0", wrench=wrench(f["measured"]))
        yield "/force/reference", t, dict(frame="tool0", wrench=wrench(f["reference"]))
        yield "/force/status", t, dict(
            frame="tool0",
            measured_axes=len(f["measured"]),
            reference_axes=len(f["reference"]),
            conditioned=f["conditioned"],
            sensor_fault=f["sensor_fault"],
        )
        yield "/tcp_pose", t, dict(frame="base_link", position=p["position"], orientation=p["orientation"])
        yield "/tcp_pose/setpoint", t, dict(frame="base_link", point=p["setpoint"])
        yield "/tcp_pose/commanded", t, dict(frame="base_link", point=p["commanded"])
        for topic, pos, vel in [
            ("/joint_states", j["q"], j["dq"]),
            ("/joint_states/motor", j["theta"], j["dtheta"]),
            ("/joint_states/command", j["q_d"], []),
        ]:
            n = max(len(pos), len(vel))
            yield topic, t, dict(frame="", name=JOINTS[:n], position=pos, velocity=vel, effort=[])
        yield "/controller", t, dict(
            frame="tool0",
            u=c["u"],
            force_error=c["force_error"],
            k_se=c["k_se"],
            k_se_cov=c["k_se_cov"],
            k_f=c["k_f"],
            lambda_=c["forgetting_factor"],
            estimator_updating=c["estimator_updating"],
            guard_fault=c["guard_fault"],
            sensor_fault=c["sensor_fault"],
        )
        if s["event"] is not None:
            kind, text = s["event"]
            yield "/events", t, dict(frame="", kind=["phase", "fault", "message"].index(kind), text=text)


def fields(topic: str, m: Any) -> Tuple[int, Dict[str, Any]]:
    """The stamp (ns) and the fields of a decoded message, as
    :func:`expected_messages` gives them; works on the objects of both
    ``rosbags`` and ``mcap_ros2``."""
    stamp = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
    out: Dict[str, Any] = {"frame": m.header.frame_id}
    v3 = lambda v: [v.x, v.y, v.z]  # noqa: E731
    arr = lambda a: [float(x) for x in a]  # noqa: E731
    if topic.startswith("/force/") and topic != "/force/status":
        out["wrench"] = v3(m.wrench.force) + v3(m.wrench.torque)
    elif topic == "/force/status":
        out.update(
            measured_axes=m.measured_axes,
            reference_axes=m.reference_axes,
            conditioned=arr(m.conditioned),
            sensor_fault=m.sensor_fault,
        )
    elif topic == "/tcp_pose":
        o = m.pose.orientation
        out.update(position=v3(m.pose.position), orientation=[o.x, o.y, o.z, o.w])
    elif topic.startswith("/tcp_pose/"):
        out["point"] = v3(m.point)
    elif topic.startswith("/joint_states"):
        out.update(name=list(m.name), position=arr(m.position), velocity=arr(m.velocity), effort=arr(m.effort))
    elif topic == "/controller":
        for name in ["u", "force_error", "k_se", "k_se_cov", "k_f"]:
            out[name] = arr(getattr(m, name))
        # "lambda" is a Python keyword: rosbags names the field lambda_.
        out["lambda_"] = getattr(m, "lambda_", None) if hasattr(m, "lambda_") else getattr(m, "lambda")
        out.update(estimator_updating=m.estimator_updating, guard_fault=m.guard_fault, sensor_fault=m.sensor_fault)
    elif topic == "/events":
        out.update(kind=m.kind, text=m.text)
    return stamp, out


def assert_same(got: Dict[str, Any], want: Dict[str, Any], where: str) -> None:
    assert got.keys() == want.keys(), where
    for key, w in want.items():
        if isinstance(w, list) and w and isinstance(w[0], float):
            # Bit for bit, NaN included.
            np.testing.assert_array_equal(np.asarray(got[key], float), np.asarray(w, float), err_msg=f"{where} {key}")
        else:
            assert got[key] == w, f"{where} {key}: {got[key]!r} != {w!r}"


def check_messages(decoded: List[Tuple[str, int, Any]], ks: range, prefix: bool = False) -> None:
    """``decoded``: (topic, log time, message object) in file order: every
    message written for ``ks``, or with ``prefix`` the first of them."""
    want = list(expected_messages(ks))
    if prefix:
        want = want[: len(decoded)]
    assert [(t, ns) for t, ns, _ in decoded] == [(t, ns) for t, ns, _ in want]
    for i, ((topic, log_time, msg), (_, _, w)) in enumerate(zip(decoded, want)):
        stamp, got = fields(topic, msg)
        assert stamp == log_time, f"{topic} #{i}: header.stamp {stamp} != log time {log_time}"
        assert_same(got, w, f"{topic} #{i}")


def rosbags_messages(path: pathlib.Path) -> List[Tuple[str, int, Any]]:
    """Every message, deserialized by rosbags with the types defined by the
    schemas in the file (nothing registered beforehand)."""
    out = []
    with BagReader(path) as bag:
        store = get_typestore(Stores.EMPTY)
        types: Dict[str, Any] = {}
        for conn in bag.connections:
            assert conn.msgdef.format.name == "MSG", conn.topic
            types.update(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        store.register(types)
        for conn, t, raw in bag.messages():
            msg = store.deserialize_cdr(raw, conn.msgtype)
            # rosbags' serializer gives the same bytes back.
            assert bytes(store.serialize_cdr(msg, conn.msgtype)) == bytes(raw), conn.topic
            out.append((conn.topic, t, msg))
    return out


def mcap_ros2_messages(path: pathlib.Path, stream: bool = False) -> List[Tuple[str, int, Any]]:
    out = []
    with open(path, "rb") as f:
        factories = [DecoderFactory()]
        reader = NonSeekingReader(f, decoder_factories=factories) if stream else make_reader(f, decoder_factories=factories)
        try:
            for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
                assert (schema.encoding, channel.message_encoding) == ("ros2msg", "cdr")
                out.append((channel.topic, message.log_time, decoded))
        except EndOfFile:
            assert stream, "only a truncated file ends early"
    return out


def test_rosbags_and_mcap_ros2_read_every_message_as_written(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    with forcectl.LogWriter(path, format="ros2", chunk_bytes=4096) as log:
        write(log, range(N))
    check_messages(rosbags_messages(path), range(N))
    check_messages(mcap_ros2_messages(path), range(N))


def test_the_standard_schemas_define_the_ros_2_types(tmp_path: pathlib.Path) -> None:
    """The definitions in the file parse, in rosbags, to the very types of
    its built-in ROS 2 Humble store."""
    path = tmp_path / "types.mcap"
    with forcectl.LogWriter(path, format="ros2") as log:
        write(log, range(3))
    types: Dict[str, Any] = {}
    with BagReader(path) as bag:
        for conn in bag.connections:
            types.update(get_types_from_msg(conn.msgdef.data, conn.msgtype))
    standard = [t for t in types if not t.startswith("forcectl_msgs/")]
    assert {
        "geometry_msgs/msg/WrenchStamped",
        "geometry_msgs/msg/PointStamped",
        "sensor_msgs/msg/JointState",
        "geometry_msgs/msg/PoseStamped",
        "std_msgs/msg/Header",
        "builtin_interfaces/msg/Time",
    } <= set(standard)
    humble = get_typestore(Stores.ROS2_HUMBLE)
    for name in standard:
        assert types[name] == humble.fielddefs[name], name


def test_read_log_reads_both_formats_into_the_same_channels(tmp_path: pathlib.Path) -> None:
    paths = {}
    for fmt in ["json", "ros2"]:
        paths[fmt] = tmp_path / f"run-{fmt}.mcap"
        with forcectl.LogWriter(paths[fmt], format=fmt) as log:  # type: ignore[arg-type]
            write(log, range(N))
    a, b = forcectl.read_log(paths["json"]), forcectl.read_log(paths["ros2"])
    assert a.counts() == b.counts() == {"/force": N, "/pose": N, "/joints": N, "/controller": N, "/events": 6}
    for name in ["force", "pose", "joints", "controller", "events"]:
        ca, cb = getattr(a, name), getattr(b, name)
        assert ca.fields == cb.fields, name
        for col in ca.fields:
            np.testing.assert_array_equal(getattr(ca, col), getattr(cb, col), err_msg=f"{name}.{col}")
    assert math.isnan(b.force.measured[5, 0])
    with pytest.raises(ValueError, match="'json' or 'ros2'"):
        forcectl.LogWriter(tmp_path / "x.mcap", format="yaml")  # type: ignore[arg-type]


CHILD = """
import os, signal, sys
sys.path.insert(0, {tests!r})
import forcectl, test_log_ros2 as t
log = forcectl.LogWriter({path!r}, format="ros2", chunk_bytes=3000)
t.write(log, range({n}))
os.kill(os.getpid(), signal.SIGKILL)
"""


def _recover(src: pathlib.Path, dst: pathlib.Path) -> None:
    """Rewrites the readable part of a file whose writer died into a complete
    MCAP file (what ``mcap recover`` does), with the ``mcap`` package."""
    with open(src, "rb") as f, open(dst, "wb") as out:
        w = McapWriter(out, compression=CompressionType.NONE)
        w.start(profile="ros2", library="test recover")
        schemas: Dict[int, int] = {}
        channels: Dict[int, int] = {}
        try:
            for schema, channel, message in NonSeekingReader(f).iter_messages(log_time_order=False):
                assert schema is not None
                if schema.id not in schemas:
                    schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
                if channel.id not in channels:
                    channels[channel.id] = w.register_channel(
                        channel.topic, channel.message_encoding, schemas[schema.id], channel.metadata
                    )
                w.add_message(channels[channel.id], message.log_time, message.data, message.publish_time,
                              message.sequence)
        except EndOfFile:
            pass
        w.finish()


def test_a_killed_writer_leaves_a_file_both_tools_read_to_its_last_chunk(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "killed.mcap"
    n = 400
    code = CHILD.format(tests=str(TESTS), path=str(path), n=n)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()

    log = forcectl.read_log(path)
    assert log.truncated
    counts = log.counts()
    # The file is a prefix of what was written: whole samples only (the
    # messages of a sample share a chunk), cut inside the run.
    assert 0 < counts["/controller"] < n and counts["/force"] <= counts["/controller"] + 1, counts
    messages = 3 * (counts["/force"] + counts["/pose"] + counts["/joints"]) + counts["/controller"] + counts["/events"]

    streamed = mcap_ros2_messages(path, stream=True)
    assert len(streamed) == messages
    check_messages(streamed, range(n), prefix=True)

    # rosbags needs the footer, which a killed writer never wrote...
    with pytest.raises(ReaderError, match="magic"):
        with BagReader(path):
            pass
    # ... so the readable part is rewritten as a complete file first.
    recovered = tmp_path / "recovered.mcap"
    _recover(path, recovered)
    from_rosbags = rosbags_messages(recovered)
    assert len(from_rosbags) == messages
    check_messages(from_rosbags, range(n), prefix=True)
    again = forcectl.read_log(recovered)
    assert again.counts() == counts and not again.truncated
    np.testing.assert_array_equal(again.force.measured, log.force.measured)
