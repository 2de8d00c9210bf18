"""Topic names, schema names and versions, frames and metadata record names of a tlp-env
MCAP recording: the one place where they are defined (:data:`TOPICS`; the table of
``docs/telemetry.md``, "Topics and schemas").

A recording holds one episode of one (sub-)environment. Message log and publish times are
the **simulated** time in nanoseconds (an episode starts at 0), so two recordings of the
same episode are identical but for their ``created_utc``.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "ANCHOR_FRAME",
    "FILE_FORMAT_VERSION",
    "HULL_FRAME",
    "METADATA_EPISODE",
    "METADATA_EPISODE_END",
    "METADATA_RECOVERY",
    "PROFILE",
    "TOPICS",
    "TOPIC_SCENE",
    "TOPIC_TELEMETRY",
    "TOPIC_TENDON",
    "TOPIC_TRANSFORM",
    "TopicSpec",
]

#: Version of the file layout (topics, metadata records); bumped on incompatible changes.
FILE_FORMAT_VERSION = 1

#: MCAP header profile (no standard profile applies: protobuf messages, custom metadata).
PROFILE = ""

TOPIC_TELEMETRY = "/tlp/telemetry"
TOPIC_TENDON = "/tlp/tendon"
TOPIC_TRANSFORM = "/tlp/hull/transform"
TOPIC_SCENE = "/tlp/scene"

#: Root frame: origin at the tendon anchor on the seabed, ``X`` horizontal along the waves
#: (the physics' ``+y``), ``Z`` up (the physics' ``+x``), ``Y = Z x X`` (right-handed).
ANCHOR_FRAME = "anchor"
#: Hull frame: origin at the keel pin (the tendon top), ``Z`` along the hull axis.
HULL_FRAME = "hull"

#: MCAP metadata record written when an episode starts: everything needed to re-simulate it.
METADATA_EPISODE = "tlp_env.episode"
#: MCAP metadata record written when the file is finished (absent from a killed recording).
METADATA_EPISODE_END = "tlp_env.episode_end"
#: MCAP metadata record added by ``tlp recover`` to a salvaged file.
METADATA_RECOVERY = "tlp_env.recovery"


@dataclass(frozen=True)
class TopicSpec:
    """One channel of a recording.

    Attributes
    ----------
    topic : str
        MCAP topic name.
    schema : str
        Fully qualified protobuf message name (the MCAP schema name).
    version : int
        Schema version, stored in the channel metadata (``schema_version``); bumped when a
        field changes meaning or unit (adding fields keeps the version).
    description : str
        One line for the documentation.
    """

    topic: str
    schema: str
    version: int
    description: str


TOPICS: dict[str, TopicSpec] = {
    spec.topic: spec
    for spec in (
        TopicSpec(TOPIC_TELEMETRY, "tlp_env.telemetry.Step", 1,
                  "every scalar of a step: hull motion, tensions, waves, current, action, "
                  "stroke, reward terms, cost, termination"),
        TopicSpec(TOPIC_TENDON, "tlp_env.telemetry.TendonState", 1,
                  "tendon node heights, lateral displacements and velocities (anchor first)"),
        TopicSpec(TOPIC_TRANSFORM, "foxglove.FrameTransform", 1,
                  f"pose of the '{HULL_FRAME}' frame (keel pin) in the '{ANCHOR_FRAME}' frame"),
        TopicSpec(TOPIC_SCENE, "foxglove.SceneUpdate", 1,
                  "tendon line, hull column and water-surface line for 3D viewers"),
    )
}
