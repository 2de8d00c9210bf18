"""Protobuf schemas of a recording, built at import time from a ``FileDescriptorProto``
defined here in Python (no ``protoc`` step, no generated code).

The project's own messages live in the file ``tlp_env/telemetry.proto`` (package
``tlp_env.telemetry``); :data:`STEP_FIELDS` and :data:`TENDON_FIELDS` list their fields
with units. The hull pose and the geometry use Foxglove's well-known schemas
(``foxglove.FrameTransform``, ``foxglove.SceneUpdate`` from ``foxglove-schemas-protobuf``),
which Foxglove displays in 3D and rerun's MCAP loader turns into ``Transform3D``.

The equivalent ``.proto`` text is :func:`proto_source` (for other languages; the
descriptor here is the reference).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.descriptor_pb2 import FieldDescriptorProto

from tlp_env.physics.quantities import QUANTITIES

from .topics import TOPIC_SCENE, TOPIC_TELEMETRY, TOPIC_TENDON, TOPIC_TRANSFORM, TOPICS

__all__ = [
    "PACKAGE",
    "STEP_FIELDS",
    "TENDON_FIELDS",
    "FieldSpec",
    "Step",
    "TendonState",
    "channel_metadata",
    "file_descriptor_set",
    "message_class",
    "proto_source",
    "units",
]

PACKAGE = "tlp_env.telemetry"
_FILE_NAME = "tlp_env/telemetry.proto"

_TYPES = {
    "double": FieldDescriptorProto.TYPE_DOUBLE,
    "bool": FieldDescriptorProto.TYPE_BOOL,
    "string": FieldDescriptorProto.TYPE_STRING,
    "uint64": FieldDescriptorProto.TYPE_UINT64,
    "uint32": FieldDescriptorProto.TYPE_UINT32,
}


@dataclass(frozen=True)
class FieldSpec:
    """One protobuf field.

    Attributes
    ----------
    number : int
        Field number (never reused).
    name : str
        Field name (the telemetry key it comes from, when there is one).
    type : str
        ``double``, ``bool``, ``string``, ``uint64``, ``uint32`` or ``map<string,double>``.
    unit : str
        SI unit, ``-`` for dimensionless or not applicable.
    doc : str
        Meaning and sign convention.
    repeated : bool
        A list (numpy array in the reader).
    """

    number: int
    name: str
    type: str
    unit: str
    doc: str
    repeated: bool = False


_MAP = "map<string,double>"

#: Fields of ``tlp_env.telemetry.Step`` (topic ``/tlp/telemetry``), one message per step.
_HEADER_FIELDS: tuple[FieldSpec, ...] = (
    FieldSpec(1, "time", "double", "s", "simulated time from the episode start"),
    FieldSpec(2, "step", "uint64", "-", "step index in the episode; 0 is the state after reset"),
    FieldSpec(3, "episode", "uint32", "-", "episode index of this recorder (0 first)"),
)

_STEP_RECORD_FIELDS: tuple[FieldSpec, ...] = (
    FieldSpec(21, "action", "double", "-",
              "the action passed to step(), flattened (empty after reset)", repeated=True),
    FieldSpec(22, "action_applied", "double", "-",
              "the action as the environment applied it (telemetry 'action')"),
    FieldSpec(23, "reward", "double", "-", "reward returned by step() (0 after reset)"),
    FieldSpec(24, "reward_terms", _MAP, "-", "the reward_* terms of the telemetry, by name"),
    FieldSpec(25, "cost", "double", "-", "constraint cost of the step"),
    FieldSpec(26, "terminated", "bool", "-", "step() returned terminated"),
    FieldSpec(27, "truncated", "bool", "-", "step() returned truncated"),
    FieldSpec(28, "failure", "string", "-", "termination reason ('' if none)"),
    FieldSpec(29, "observation", "double", "-", "the observation returned, flattened",
              repeated=True),
    FieldSpec(30, "extra", _MAP, "-",
              "other numeric telemetry and info entries, by name (info entries as 'info.KEY')"),
)

#: The physics quantities' fields: every row of the quantity table with a field number
#: (``tlp_env.physics.quantities.QUANTITIES``; ``time`` is field 1 of the header).
QUANTITY_FIELDS: tuple[FieldSpec, ...] = tuple(
    FieldSpec(q.field, q.name, "bool" if q.kind == "bool" else "double", q.unit,
              q.description)
    for q in QUANTITIES if q.field is not None and q.name != "time")

#: Fields of ``tlp_env.telemetry.Step`` (topic ``/tlp/telemetry``), one message per step.
STEP_FIELDS: tuple[FieldSpec, ...] = tuple(sorted(
    (*_HEADER_FIELDS, *QUANTITY_FIELDS, *_STEP_RECORD_FIELDS), key=lambda f: f.number))

#: Fields of ``tlp_env.telemetry.TendonState`` (topic ``/tlp/tendon``), one per step.
TENDON_FIELDS: tuple[FieldSpec, ...] = (
    FieldSpec(1, "time", "double", "s", "simulated time"),
    FieldSpec(2, "step", "uint64", "-", "step index in the episode"),
    FieldSpec(3, "x", "double", "m", "node heights above the anchor (anchor first)",
              repeated=True),
    FieldSpec(4, "y", "double", "m", "node lateral displacements along +y", repeated=True),
    FieldSpec(5, "velocity", "double", "m/s", "node lateral velocities", repeated=True),
    FieldSpec(6, "tension", "double", "N",
              "axial tension at the nodes, when the environment reports 'tendon_tension'",
              repeated=True),
)

_MESSAGES = {"Step": STEP_FIELDS, "TendonState": TENDON_FIELDS}


def _file_descriptor_proto() -> descriptor_pb2.FileDescriptorProto:
    fdp = descriptor_pb2.FileDescriptorProto(name=_FILE_NAME, package=PACKAGE, syntax="proto3")
    for msg_name, specs in _MESSAGES.items():
        msg = fdp.message_type.add(name=msg_name)
        for spec in specs:
            field = msg.field.add(name=spec.name, number=spec.number)
            if spec.type == _MAP:
                entry_name = "".join(p.capitalize() for p in spec.name.split("_")) + "Entry"
                entry = msg.nested_type.add(name=entry_name)
                entry.options.map_entry = True
                entry.field.add(name="key", number=1, type=_TYPES["string"],
                                label=FieldDescriptorProto.LABEL_OPTIONAL)
                entry.field.add(name="value", number=2, type=_TYPES["double"],
                                label=FieldDescriptorProto.LABEL_OPTIONAL)
                field.type = FieldDescriptorProto.TYPE_MESSAGE
                field.type_name = f".{PACKAGE}.{msg_name}.{entry_name}"
                field.label = FieldDescriptorProto.LABEL_REPEATED
            else:
                field.type = _TYPES[spec.type]
                field.label = (FieldDescriptorProto.LABEL_REPEATED if spec.repeated
                               else FieldDescriptorProto.LABEL_OPTIONAL)
    return fdp


_POOL = descriptor_pool.DescriptorPool()
_POOL.Add(_file_descriptor_proto())

#: Message class of ``tlp_env.telemetry.Step``.
Step: Any = message_factory.GetMessageClass(_POOL.FindMessageTypeByName(f"{PACKAGE}.Step"))
#: Message class of ``tlp_env.telemetry.TendonState``.
TendonState: Any = message_factory.GetMessageClass(
    _POOL.FindMessageTypeByName(f"{PACKAGE}.TendonState"))


def message_class(topic: str) -> Any:
    """The protobuf message class of a topic of :data:`~logging_tools.topics.TOPICS`."""
    if topic == TOPIC_TELEMETRY:
        return Step
    if topic == TOPIC_TENDON:
        return TendonState
    if topic == TOPIC_TRANSFORM:
        from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform

        return FrameTransform
    if topic == TOPIC_SCENE:
        from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

        return SceneUpdate
    raise ValueError(f"unknown topic {topic!r}; topics are {sorted(TOPICS)}")


def file_descriptor_set(message_cls: Any) -> bytes:
    """Serialized ``FileDescriptorSet`` of a message class and its dependencies (the MCAP
    schema data for the ``protobuf`` encoding)."""
    fds = descriptor_pb2.FileDescriptorSet()
    seen: set[str] = set()

    def add(fd: Any) -> None:
        for dep in fd.dependencies:
            if dep.name not in seen:
                seen.add(dep.name)
                add(dep)
        fd.CopyToProto(fds.file.add())

    add(message_cls.DESCRIPTOR.file)
    return fds.SerializeToString()


def units(topic: str) -> dict[str, str]:
    """Field name -> unit for the project topics (``{}`` for the Foxglove ones, which are
    in metres and radians as quaternions)."""
    specs = {TOPIC_TELEMETRY: STEP_FIELDS, TOPIC_TENDON: TENDON_FIELDS}.get(topic, ())
    return {s.name: s.unit for s in specs}


def channel_metadata(topic: str) -> dict[str, str]:
    """The MCAP channel metadata of a topic: ``schema_version`` and, for the project's
    topics, ``units`` (JSON, field -> unit)."""
    import json

    meta = {"schema_version": str(TOPICS[topic].version)}
    unit = units(topic)
    if unit:
        meta["units"] = json.dumps(unit, sort_keys=True)
    return meta


def proto_source() -> str:
    """The ``.proto`` text equivalent to the descriptor built here (documentation)."""
    lines = ['syntax = "proto3";', "", f"package {PACKAGE};", ""]
    for msg_name, specs in _MESSAGES.items():
        lines.append(f"message {msg_name} {{")
        for s in specs:
            typ = s.type if s.type == _MAP else ("repeated " if s.repeated else "") + s.type
            typ = typ.replace(",", ", ")
            lines.append(f"  {typ} {s.name} = {s.number};  // [{s.unit}] {s.doc}")
        lines.append("}")
        lines.append("")
    return "\n".join(lines)
