"""Foxglove scene geometry of a recording: the ``foxglove.SceneUpdate`` of a step.

The scene shows, in the ``anchor`` frame (:mod:`~logging_tools.geometry`), the tendon as a
line through its nodes, the hull column locked to the ``hull`` frame, and the water surface
as a line: the ramped linear-wave elevation of the episode's sea state (the ramp of
:func:`logging_tools.geometry.ramp`) above the mean water level ``depth`` [m]. The constant
entities are built once; :meth:`SceneGeometry.scene` adds the timestamp and the points of a
step (the protobuf classes of ``foxglove-schemas-protobuf``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .topics import ANCHOR_FRAME, HULL_FRAME

__all__ = ["SceneGeometry", "log_time"]


def log_time(t: float) -> int:
    """Simulated time [s] -> MCAP log time [ns] (clipped at 0)."""
    return max(0, round(t * 1e9))


class SceneGeometry:
    """The platform's geometry for the scene, and its water line.

    Parameters
    ----------
    config : Mapping or None
        ``TLPConfig.to_dict()`` (tendon length and outer diameter, hull length and outer
        diameter, water depth [m], gravity [m/s2], wave ramp duration [s]); None: zeros.
    sea_state : Mapping or None
        ``SeaState.to_dict()`` of the episode (None: no water line).
    water_points : int
        Points of the water line (< 2: none).
    water_half_width : float
        Half-length [m] of the water line, centred on the anchor.

    Attributes
    ----------
    tendon_length, tendon_diameter, hull_length, hull_diameter, depth : float
        [m], from ``config``.
    """

    def __init__(self, config: Mapping[str, Any] | None, sea_state: Mapping[str, Any] | None,
                 water_points: int, water_half_width: float) -> None:
        cfg = config or {}
        self.tendon_length = float(cfg.get("tendon", {}).get("length", 0.0))
        self.tendon_diameter = float(cfg.get("tendon", {}).get("outer_diameter", 1.0))
        self.hull_length = float(cfg.get("hull", {}).get("length", 0.0))
        self.hull_diameter = float(cfg.get("hull", {}).get("outer_diameter", 0.0))
        self.depth = float(cfg.get("site", {}).get("depth", 0.0))
        self._water: tuple[Any, np.ndarray, np.ndarray, float] | None = None
        self._entities: tuple[Any, ...] | None = None
        self._message: Any = None
        if sea_state and cfg and water_points >= 2:
            self._setup_water(sea_state, cfg, water_points, water_half_width)

    def _setup_water(self, sea_state: Mapping[str, Any], cfg: Mapping[str, Any],
                     points: int, half_width: float) -> None:
        from tlp_env.sea import SeaState, wave_components

        sea = SeaState.from_dict(dict(sea_state))
        ys = np.linspace(-half_width, half_width, points)
        ramp = float(cfg.get("numerics", {}).get("ramp_duration", 0.0))
        if not sea.has_waves:
            self._water = (None, ys, None, ramp)
            return
        comps = wave_components(sea, self.depth, float(cfg["site"].get("gravity", 9.81)))
        # cos(k y + eps - w t) = cos(k y + eps) cos(w t) + sin(k y + eps) sin(w t)
        phase = comps.k[None, :] * ys[:, None] + comps.phase[None, :]
        self._water = (comps, ys, (np.cos(phase), np.sin(phase)), ramp)

    def water_line(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(y [m], surface height above the anchor [m]) of the water line at time ``t``."""
        assert self._water is not None
        comps, ys, tables, ramp = self._water
        if comps is None:
            return ys, np.full(ys.shape, self.depth)
        wt = comps.omega * t
        eta = tables[0] @ (comps.amplitude * np.cos(wt)) + tables[1] @ (
            comps.amplitude * np.sin(wt))
        # geometry.ramp at one time
        r = 1.0 if t >= ramp or ramp <= 0.0 else 0.5 * (1 - math.cos(math.pi * max(t, 0) / ramp))
        return ys, self.depth + r * eta

    def _templates(self) -> tuple[Any, ...]:
        """The entities of the SceneUpdate without their timestamps and points (built once)."""
        if self._entities is None:
            from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
            from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity

            def line(entity: Any, thickness: float, scale_invariant: bool,
                     rgba: tuple[float, ...]) -> None:
                msg = entity.lines.add(type=LinePrimitive.LINE_STRIP, thickness=thickness,
                                       scale_invariant=scale_invariant)
                msg.pose.orientation.w = 1.0
                msg.color.r, msg.color.g, msg.color.b, msg.color.a = rgba

            tendon = SceneEntity(frame_id=ANCHOR_FRAME, id="tendon")
            line(tendon, self.tendon_diameter, False, (0.85, 0.35, 0.1, 1.0))
            water = SceneEntity(frame_id=ANCHOR_FRAME, id="water")
            line(water, 2.0, True, (0.1, 0.4, 0.9, 1.0))
            hull = SceneEntity(frame_id=HULL_FRAME, id="hull", frame_locked=True)
            if self.hull_length > 0.0:  # the column, keel at the frame origin
                cyl = hull.cylinders.add(bottom_scale=1.0, top_scale=1.0)
                cyl.pose.position.z = 0.5 * self.hull_length
                cyl.pose.orientation.w = 1.0
                cyl.size.x = cyl.size.y = self.hull_diameter
                cyl.size.z = self.hull_length
                cyl.color.r, cyl.color.g, cyl.color.b, cyl.color.a = 0.8, 0.8, 0.85, 1.0
            self._entities = (tendon, hull, water)
        return self._entities

    def scene(self, t: float, x: np.ndarray, y: np.ndarray) -> bytes:
        """A serialized ``foxglove.SceneUpdate`` at ``t`` [s]: the tendon line through the
        nodes (heights ``x``, lateral displacements ``y`` [m]) and the water line in the
        anchor frame, the hull column locked to the hull frame (one message kept and
        updated in place: its points are set, not rebuilt)."""
        if self._message is None:
            from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

            self._message = SceneUpdate()
            entities = self._templates()
            for template in entities if self._water is not None else entities[:2]:
                self._message.entities.add().CopyFrom(template)
        msg = self._message
        sec, nanos = divmod(log_time(t), 1_000_000_000)
        for entity in msg.entities:
            entity.timestamp.seconds, entity.timestamp.nanos = sec, nanos
        _set_points(msg.entities[0].lines[0].points, _floats(y), _floats(x))
        if self._water is not None:
            ys, zs = self.water_line(t)
            _set_points(msg.entities[2].lines[0].points, ys.tolist(), zs.tolist())
        return msg.SerializeToString()


def _floats(values: Any) -> list[float]:
    """``values`` as a list of floats (a list as it is)."""
    return values if type(values) is list else np.asarray(values, dtype=float).ravel().tolist()


def _set_points(points: Any, xs: list[float], zs: list[float]) -> None:
    """Set a repeated ``foxglove.Point3`` field to ``(x, 0, z)`` points."""
    if len(points) != len(xs):
        del points[:]
        for _ in xs:
            points.add()
    for point, px, pz in zip(points, xs, zs, strict=True):
        point.x = px
        point.z = pz
