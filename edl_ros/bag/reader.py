"""Read rosbag2-layout MCAP bags back (ROS-free), with clear errors for damaged files.

Messages come in file order (the order they were written), decoded with mcap-ros2-support's
dynamic decoder from the schema stored in the file. A truncated or corrupt file raises
:class:`BagReadError` naming the file and the damage; with ``tolerant=True`` every message
before the damage is yielded instead and the damage is only warned about.
"""

from __future__ import annotations

import struct
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel, Footer, Message, Schema
from mcap.stream_reader import CRCValidationError, StreamReader
from mcap_ros2.decoder import DecoderFactory
from zstandard import ZstdError

__all__ = [
    "BagMessage",
    "BagReadError",
    "TopicInfo",
    "bag_files",
    "read_messages",
    "summary_topics",
    "topics",
]

_MAGIC = b"\x89MCAP0\r\n"
# what a damaged file raises while being parsed (UnicodeDecodeError is a ValueError; a
# damaged zstd-compressed chunk fails in the decompressor, before its CRC is checked)
_DAMAGE = (McapError, CRCValidationError, struct.error, EOFError, ValueError, ZstdError)


class BagReadError(RuntimeError):
    """A bag file is missing, truncated or corrupt; the message names the file."""


@dataclass(frozen=True)
class BagMessage:
    topic: str
    msg_type: str  # pkg/msg/Type (the schema name)
    log_time_ns: int
    publish_time_ns: int
    data: bytes  # the CDR bytes
    msg: Any  # decoded message (attribute access), None if decode=False


@dataclass
class TopicInfo:
    topic: str
    msg_type: str
    count: int = 0
    metadata: dict[str, str] = field(default_factory=dict)  # MCAP channel metadata


def bag_files(bag: str | Path) -> list[Path]:
    """The .mcap files of a bag directory (metadata.yaml order if present) or the file itself."""
    p = Path(bag)
    if p.is_file():
        return [p]
    if not p.is_dir():
        raise BagReadError(f"{p}: no such bag directory or .mcap file")
    meta = p / "metadata.yaml"
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text(encoding="utf-8"))["rosbag2_bagfile_information"]
            files = [p / Path(f).name for f in info["relative_file_paths"]]
        except (yaml.YAMLError, KeyError, TypeError) as exc:
            raise BagReadError(f"{meta}: not a rosbag2 metadata file ({exc})") from None
        if missing := [str(f) for f in files if not f.is_file()]:
            raise BagReadError(f"{meta}: lists files that do not exist: {missing}")
        return files
    files = sorted(p.glob("*.mcap"))
    if not files:
        raise BagReadError(f"{p}: no .mcap file in bag directory")
    return files


def _check_complete(path: Path) -> None:
    """Cheap structural check: both magics present, footer record before the trailing magic."""
    size = path.stat().st_size
    with open(path, "rb") as f:
        head = f.read(8)
        if head != _MAGIC:
            raise BagReadError(f"{path}: not an MCAP file (bad magic at start: {head!r})")
        # Footer record: opcode 0x02, length 20, then 20 bytes; then the 8-byte magic.
        if size < 8 + 29 + 8:
            raise BagReadError(f"{path}: truncated ({size} bytes, no footer)")
        f.seek(size - 8 - 29)
        tail = f.read(29 + 8)
    if tail[-8:] != _MAGIC or tail[0] != 0x02 or struct.unpack("<Q", tail[1:9])[0] != 20:
        raise BagReadError(
            f"{path}: truncated or unfinished ({size} bytes; no footer and closing magic "
            "- was the recorder killed before close()?)"
        )


class _Scan:
    """Linear pass over one file's records; turns damage into BagReadError or a warning."""

    def __init__(self, path: Path, tolerant: bool) -> None:
        self.path = path
        self.tolerant = tolerant
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.messages = 0

    def messages_iter(self) -> Iterator[tuple[Channel, Schema | None, Message]]:
        if not self.tolerant:
            _check_complete(self.path)
        with open(self.path, "rb") as f:
            try:
                for rec in StreamReader(f, validate_crcs=True).records:
                    if isinstance(rec, Schema):
                        self.schemas[rec.id] = rec
                    elif isinstance(rec, Channel):
                        self.channels[rec.id] = rec
                    elif isinstance(rec, Message):
                        ch = self.channels.get(rec.channel_id)
                        if ch is None:
                            raise BagReadError(
                                f"{self.path}: message on unknown channel {rec.channel_id}"
                            )
                        self.messages += 1
                        yield ch, self.schemas.get(ch.schema_id), rec
                    elif isinstance(rec, Footer):
                        return
            except BagReadError:
                raise
            except _DAMAGE as exc:
                self._damage(f, exc)

    def _damage(self, f: Any, exc: BaseException) -> None:
        size = self.path.stat().st_size
        if isinstance(exc, EndOfFile):
            what = "file ends before the footer (unfinished: writer killed before close?)"
        else:
            what = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        problem = (
            f"{self.path}: damaged near byte {f.tell()} of {size}, after "
            f"{self.messages} complete messages: {what}"
        )
        if not self.tolerant:
            raise BagReadError(problem) from exc
        warnings.warn(problem, stacklevel=4)


def read_messages(
    bag: str | Path,
    topics: Iterable[str] | None = None,
    *,
    tolerant: bool = False,
    decode: bool = True,
) -> Iterator[BagMessage]:
    """Iterate the messages of a bag directory or ``.mcap`` file in file order.

    ``tolerant=False``: an unfinished/truncated/corrupt file raises :class:`BagReadError`
    (before any message for a missing footer, at the damage for a corrupt chunk).
    ``tolerant=True``: yields every message of the complete chunks, then warns.
    """
    wanted = None if topics is None else set(topics)
    factory = DecoderFactory()
    for path in bag_files(bag):
        decoders: dict[int, Any] = {}
        for ch, schema, rec in _Scan(path, tolerant).messages_iter():
            if wanted is not None and ch.topic not in wanted:
                continue
            msg = None
            if decode:
                if ch.id not in decoders:
                    decoders[ch.id] = factory.decoder_for(ch.message_encoding, schema)
                if decoders[ch.id] is None:
                    raise BagReadError(
                        f"{path}: no ROS 2 decoder for topic {ch.topic} "
                        f"(message encoding {ch.message_encoding!r}, schema "
                        f"{schema.encoding if schema else None!r})"
                    )
                msg = decoders[ch.id](rec.data)
            yield BagMessage(
                ch.topic,
                schema.name if schema else "",
                rec.log_time,
                rec.publish_time,
                bytes(rec.data),
                msg,
            )


def summary_topics(bag: str | Path) -> set[str] | None:
    """The topics of the bag's channels as its files' summary sections list them, without
    reading a message (a finished file's footer points at its summary), or None when a
    file has no readable summary (unfinished or damaged: only a full read can say)."""
    from mcap.reader import make_reader

    out: set[str] = set()
    for path in bag_files(bag):
        try:
            _check_complete(path)
            with open(path, "rb") as f:
                summary = make_reader(f).get_summary()
        except (BagReadError, *_DAMAGE):
            return None
        if summary is None:
            return None
        out.update(ch.topic for ch in summary.channels.values())
    return out


def topics(bag: str | Path, *, tolerant: bool = False) -> dict[str, TopicInfo]:
    """Topic name -> type, message count and channel metadata (counted by reading the bag)."""
    out: dict[str, TopicInfo] = {}
    for path in bag_files(bag):
        scan = _Scan(path, tolerant)
        counts: dict[str, int] = {}
        for ch, _schema, _rec in scan.messages_iter():
            counts[ch.topic] = counts.get(ch.topic, 0) + 1
        for ch in scan.channels.values():
            schema = scan.schemas.get(ch.schema_id)
            info = out.setdefault(ch.topic, TopicInfo(ch.topic, schema.name if schema else ""))
            info.metadata = dict(ch.metadata)
            info.count += counts.pop(ch.topic, 0)
    return out
