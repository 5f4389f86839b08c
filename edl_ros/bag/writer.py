"""rosbag2-compatible MCAP bag writer (ROS-free).

Writes ``<bag_dir>/<name>_0.mcap`` plus ``<bag_dir>/metadata.yaml`` the way rosbag2 (Jazzy,
storage plugin ``rosbag2_storage_mcap``) does:

* MCAP header: profile ``ros2``; library names this writer (rosbag2 writes ``libmcap X.Y.Z``);
* one schema per type: name ``pkg/msg/Type``, encoding ``ros2msg``, text from
  :func:`edl_ros.bag.schema.message_definition`;
* one channel per topic: message encoding ``cdr``, metadata ``offered_qos_profiles`` (YAML
  string, metadata version 9 form: policy names, not numbers) and ``topic_type_hash``;
* a metadata record ``rosbag2`` with key ``serialized_metadata`` (the BagMetadata YAML), written
  at open and again at close, as rosbag2's SequentialWriter does;
* ``metadata.yaml`` (``rosbag2_bagfile_information``, version 9) at close.

Chunks are zstd-compressed by default (MCAP chunk compression, what rosbag2's ``zstd_fast``
/ ``zstd_small`` storage presets give; readers decompress transparently): a nominal EDL bag
is several times smaller. Differences from rosbag2, on purpose: chunks are small (256 KiB
of uncompressed records by default, rosbag2 uses libmcap's 768 KiB) and carry CRCs (rosbag2
sets ``noChunkCRC``), and every finished chunk goes straight to the OS, so the file of a
killed process reads back up to its last whole chunk.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import yaml
from mcap.writer import CompressionType, Writer

from .schema import message_definition, normalize_type, type_hash

__all__ = ["BagWriter", "QosSpec", "qos_profile_dict", "qos_yaml"]

METADATA_VERSION = 9
INFINITE = {"sec": 9223372036, "nsec": 854775807}  # RMW_DURATION_INFINITE, as Jazzy records it
try:
    LIBRARY = f"edl_ros.bag (python mcap {version('mcap')})"
except PackageNotFoundError:  # pragma: no cover
    LIBRARY = "edl_ros.bag"
_ALLOWED = {
    "reliability": ("reliable", "best_effort"),
    "durability": ("volatile", "transient_local"),
    "history": ("keep_last", "keep_all"),
}


@dataclass(frozen=True)
class QosSpec:
    """The QoS policies the bench uses; rendered to the rosbag2 YAML form."""

    reliability: str = "reliable"  # reliable | best_effort
    durability: str = "volatile"  # volatile | transient_local
    history: str = "keep_last"  # keep_last | keep_all
    depth: int = 10

    @classmethod
    def coerce(cls, qos: Any) -> QosSpec:
        """From None, a QosSpec, a mapping or anything with those attributes (rclpy QoSProfile)."""
        if qos is None:
            return cls()
        if isinstance(qos, QosSpec):
            return qos
        get = qos.get if isinstance(qos, Mapping) else lambda k, d: getattr(qos, k, d)
        vals = {}
        for key in ("reliability", "durability", "history"):
            v = get(key, getattr(cls, key))
            v = getattr(v, "name", v)  # rclpy policy enums
            vals[key] = str(v).lower()
        return cls(**vals, depth=int(get("depth", cls.depth)))

    def __post_init__(self) -> None:
        for key, ok in _ALLOWED.items():
            if getattr(self, key) not in ok:
                raise ValueError(f"QoS {key} must be one of {ok}, got {getattr(self, key)!r}")
        if self.depth < 0:
            raise ValueError(f"QoS depth must be >= 0, got {self.depth}")


def qos_profile_dict(qos: Any) -> dict[str, Any]:
    """One offered QoS profile in rosbag2's version-9 YAML layout (keys in rosbag2's order)."""
    q = QosSpec.coerce(qos)
    return {
        "history": q.history,
        "depth": q.depth,
        "reliability": q.reliability,
        "durability": q.durability,
        "deadline": dict(INFINITE),
        "lifespan": dict(INFINITE),
        "liveliness": "automatic",
        "liveliness_lease_duration": dict(INFINITE),
        "avoid_ros_namespace_conventions": False,
    }


class _Dumper(yaml.SafeDumper):
    """Block style with indented sequences, as yaml-cpp (rosbag2) emits."""

    def increase_indent(self, flow: bool = False, indentless: bool = False) -> None:
        super().increase_indent(flow, False)


def _dump(obj: Any) -> str:
    return yaml.dump(obj, Dumper=_Dumper, sort_keys=False, default_flow_style=False)


def qos_yaml(qos: Any) -> str:
    """The channel metadata ``offered_qos_profiles`` string (a one-profile YAML sequence)."""
    return _dump([qos_profile_dict(qos)]).rstrip("\n")


class _DirectStream:
    """Unbuffered file for mcap.Writer: every write reaches the OS at once (survives SIGKILL)."""

    def __init__(self, path: Path) -> None:
        self._raw = open(path, "xb", buffering=0)  # noqa: SIM115 - closed in close()

    def write(self, data: bytes) -> int:
        view = memoryview(data)
        while view:
            n = self._raw.write(view)
            view = view[n:]
        return len(data)

    def tell(self) -> int:
        return self._raw.tell()

    def flush(self) -> None:
        pass  # nothing is buffered

    def close(self) -> None:
        if not self._raw.closed:
            os.fsync(self._raw.fileno())
            self._raw.close()

    def detach(self) -> None:
        """Close this process's handle on the file, writing nothing."""
        self._raw.close()


@dataclass
class _Topic:
    name: str
    msg_type: str
    qos: QosSpec
    type_hash: str
    channel_id: int
    count: int = 0
    last_log_time: int = 0


class BagWriter:
    """Write a rosbag2-layout MCAP bag: ``add_topic`` then ``write``; ``close`` finishes it."""

    def __init__(
        self,
        bag_dir: str | Path,
        *,
        run_name: str | None = None,
        chunk_size: int = 256 * 1024,
        compression: str | None = "zstd",
        share_roots: str | Path | Iterable[str | Path] | None = None,
        custom_data: Mapping[str, str] | None = None,
        ros_distro: str | None = None,
    ) -> None:
        """``run_name`` names the file (``<run_name>_0.mcap``; default: basename of bag_dir).

        ``compression``: ``"zstd"`` (the default), ``"lz4"`` or None (chunk compression).
        Chunks end at ``chunk_size`` bytes and at :meth:`flush`.
        """
        self.bag_dir = Path(bag_dir)
        name = run_name or self.bag_dir.resolve().name
        self.bag_dir.mkdir(parents=True, exist_ok=True)
        if (self.bag_dir / "metadata.yaml").exists() or any(self.bag_dir.glob("*.mcap")):
            raise FileExistsError(f"bag directory {self.bag_dir} already holds a bag")
        self.file_name = f"{name}_0.mcap"
        self.path = self.bag_dir / self.file_name
        self._share_roots = share_roots
        self._custom = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._distro = ros_distro or os.environ.get("ROS_DISTRO") or "jazzy"
        kinds = {"": CompressionType.NONE, "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}
        if (compression or "") not in kinds:
            raise ValueError(f"compression must be None, 'zstd' or 'lz4', got {compression!r}")
        ctype = kinds[compression or ""]
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self._start: int | None = None
        self._end = 0
        self._closed = False
        self._stream = _DirectStream(self.path)
        self._mcap = Writer(self._stream, chunk_size=chunk_size, compression=ctype)
        self._mcap.start(profile="ros2", library=LIBRARY)
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": _dump(self._metadata())})

    # -- topics and messages -------------------------------------------------------------
    def add_topic(
        self, topic: str, msg_type: str, qos: Any = None, *, topic_type_hash: str | None = None
    ) -> int:
        """Register a topic (fully qualified name) of ``pkg/msg/Type``; returns its channel id."""
        self._check_open()
        full = normalize_type(msg_type)
        if topic in self._topics:
            known = self._topics[topic]
            if known.msg_type != full:
                raise ValueError(f"topic {topic} already added with type {known.msg_type}")
            return known.channel_id
        spec = QosSpec.coerce(qos)
        if full not in self._schemas:
            text = message_definition(full, self._share_roots)
            self._schemas[full] = self._mcap.register_schema(full, "ros2msg", text.encode())
        thash = type_hash(full, self._share_roots) if topic_type_hash is None else topic_type_hash
        cid = self._mcap.register_channel(
            topic,
            "cdr",
            self._schemas[full],
            {"offered_qos_profiles": qos_yaml(spec), "topic_type_hash": thash},
        )
        self._topics[topic] = _Topic(topic, full, spec, thash, cid)
        return cid

    def write(
        self, topic: str, cdr_bytes: bytes, log_time_ns: int, publish_time_ns: int | None = None
    ) -> None:
        """Append one CDR message; ``log_time_ns`` is sim time, > 0, non-decreasing per topic."""
        self._check_open()
        t = self._topics.get(topic)
        if t is None:
            raise KeyError(f"unknown topic {topic!r}: call add_topic() first")
        log_time_ns = int(log_time_ns)
        if log_time_ns <= 0:
            raise ValueError(f"{topic}: log_time must be > 0 ns (sim time), got {log_time_ns}")
        if log_time_ns < t.last_log_time:
            raise ValueError(
                f"{topic}: log_time {log_time_ns} ns goes back from {t.last_log_time} ns"
            )
        pub = log_time_ns if publish_time_ns is None else int(publish_time_ns)
        self._mcap.add_message(t.channel_id, log_time_ns, bytes(cdr_bytes), pub, sequence=0)
        t.count += 1
        t.last_log_time = log_time_ns
        self._start = log_time_ns if self._start is None else min(self._start, log_time_ns)
        self._end = max(self._end, log_time_ns)

    def flush(self) -> None:
        """End the chunk in progress now, so a kill after this loses nothing written so far."""
        self._check_open()
        self._mcap.flush()

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self._topics.values())

    @property
    def topics(self) -> list[str]:
        return list(self._topics)

    @property
    def closed(self) -> bool:
        return self._closed

    # -- metadata ------------------------------------------------------------------------
    def _metadata(self) -> dict[str, Any]:
        """BagMetadata in rosbag2's (yaml-cpp) key order, version 9."""
        count = self.message_count
        start = self._start if self._start is not None else 2**63 - 1  # rosbag2: time max
        duration = (self._end - self._start) if self._start is not None else 0
        topics = [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.msg_type,
                    "serialization_format": "cdr",
                    "offered_qos_profiles": [qos_profile_dict(t.qos)],
                    "type_description_hash": t.type_hash,
                },
                "message_count": t.count,
            }
            for t in self._topics.values()
        ]
        return {
            "version": METADATA_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": topics,
            # MCAP chunk compression is the storage's business: rosbag2 leaves these empty
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.file_name],
            "files": [
                {
                    "path": self.file_name,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": duration},
                    "message_count": count,
                }
            ],
            "custom_data": dict(self._custom) or None,
            "ros_distro": self._distro,
        }

    # -- lifecycle -----------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError(f"bag {self.path} is closed")

    def close(self) -> None:
        """Finish the MCAP file (metadata record, summary) and write metadata.yaml. Idempotent."""
        if self._closed:
            return
        self._closed = True
        meta = self._metadata()
        try:
            self._mcap.add_metadata("rosbag2", {"serialized_metadata": _dump(meta)})
            self._mcap.finish()
        finally:
            self._stream.close()
        tmp = self.bag_dir / "metadata.yaml.tmp"
        tmp.write_text(_dump({"rosbag2_bagfile_information": meta}), encoding="utf-8")
        tmp.replace(self.bag_dir / "metadata.yaml")

    def detach(self) -> None:
        """Give the file up to a forked process that writes on with this writer's copy:
        this process's handle closes, nothing more is written through it, and closing
        this writer then leaves the file alone."""
        self._closed = True
        self._stream.detach()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
