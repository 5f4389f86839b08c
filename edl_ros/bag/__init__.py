"""rosbag2-compatible MCAP bags: schema text, writer, reader (ROS-free)."""

from .reader import (
    BagMessage,
    BagReadError,
    TopicInfo,
    bag_files,
    read_messages,
    summary_topics,
    topics,
)
from .schema import (
    MessageDefinitionError,
    field_types,
    message_definition,
    normalize_type,
    short_type,
    type_hash,
)
from .writer import BagWriter, QosSpec, qos_profile_dict, qos_yaml

__all__ = [
    "BagMessage",
    "BagReadError",
    "BagWriter",
    "MessageDefinitionError",
    "QosSpec",
    "TopicInfo",
    "bag_files",
    "field_types",
    "message_definition",
    "normalize_type",
    "qos_profile_dict",
    "qos_yaml",
    "read_messages",
    "short_type",
    "summary_topics",
    "topics",
    "type_hash",
]
