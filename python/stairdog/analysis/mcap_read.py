"""Reading the MCAP files `eval --record` writes, with the `mcap` package and CRC validation.

Decoders cover every channel: protobuf Foxglove schemas (`mcap-protobuf-support`), the JSON
per-step scalars, and the ROS 2 `std_msgs/msg/String` robot description (CDR).
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
from mcap.decoder import DecoderFactory
from mcap.reader import McapReader, make_reader
from mcap.records import Schema
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

TOPICS = ["/tf", "/scene", "/goal", "/centerline", "/waypoint", "/joint_states", "/eval/step", "/robot_description"]
"""Every channel of a recording."""


def decode_ros2_string(data: bytes) -> str:
    """A CDR-serialised `std_msgs/msg/String` (4-byte encapsulation header, u32 length with the
    NUL, bytes, NUL)."""
    if len(data) < 8 or data[1] not in (0, 1):
        raise ValueError("not a CDR message")
    little = data[1] == 1
    (n,) = struct.unpack("<I" if little else ">I", data[4:8])
    if n < 1 or 8 + n > len(data) or data[8 + n - 1] != 0:
        raise ValueError("bad CDR string length")
    return data[8 : 8 + n - 1].decode("utf-8")


class JsonDecoderFactory(DecoderFactory):
    """`json` messages to Python objects."""

    def decoder_for(self, message_encoding: str, schema: Schema | None) -> Callable[[bytes], Any] | None:
        return json.loads if message_encoding == "json" else None


class Ros2StringDecoderFactory(DecoderFactory):
    """`cdr` messages of schema `std_msgs/msg/String` to `str`."""

    def decoder_for(self, message_encoding: str, schema: Schema | None) -> Callable[[bytes], Any] | None:
        if message_encoding == "cdr" and schema is not None and schema.name == "std_msgs/msg/String":
            return decode_ros2_string
        return None


def decoders() -> list[DecoderFactory]:
    """Decoder factories for every channel of a recording."""
    return [ProtobufDecoderFactory(), JsonDecoderFactory(), Ros2StringDecoderFactory()]


def open_reader(f: Any) -> McapReader:
    """A reader over an open binary file that validates chunk CRCs and decodes every channel."""
    return make_reader(f, validate_crcs=True, decoder_factories=decoders())


def check_crcs(path: str | Path) -> int:
    """Read every record of the file front to back, validating chunk and data-section CRCs
    (raises on a mismatch or a truncated file); returns the number of records."""
    with open(path, "rb") as f:
        return sum(1 for _ in StreamReader(f, validate_crcs=True).records)


@dataclass
class Episode:
    """One recorded episode, as arrays on its own time axis (s since its start)."""

    index: int
    terrain: str = ""
    level: int = 0
    mesh_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    mesh_indices: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))
    centerline: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    goal: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Goal x, y (m) and yaw (rad)."""
    waypoints: list[tuple[float, float, float, float]] = field(default_factory=list)
    """`/waypoint` markers: (t_s, x, y, yaw) of each step whose observation showed a centerline
    waypoint instead of the goal (`obs.goal_lookahead_m`); empty when the goal was always shown."""
    tf_t_s: list[float] = field(default_factory=list)
    base_xyz: list[tuple[float, float, float]] = field(default_factory=list)
    steps: list[dict[str, Any]] = field(default_factory=list)
    """The `/eval/step` records, in order."""

    def series(self, key: str) -> np.ndarray:
        """One scalar of `/eval/step` over the episode."""
        return np.array([s[key] for s in self.steps], dtype=float)

    @property
    def success(self) -> bool:
        return bool(self.steps and self.steps[-1]["success"])

    @property
    def end_reason(self) -> str | None:
        return self.steps[-1]["end_reason"] if self.steps else None


def _yaw(q: Any) -> float:
    return float(np.arctan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)))


def read_episodes(path: str | Path) -> list[Episode]:
    """Every episode of a recording. Each episode starts with its `/scene` message."""
    episodes: list[Episode] = []
    t0 = 0
    with open(path, "rb") as f:
        for _, channel, message, obj in open_reader(f).iter_decoded_messages():
            topic = channel.topic
            if topic == "/scene":
                episodes.append(Episode(index=len(episodes)))
                t0 = message.log_time
                for e in obj.entities:
                    if e.id == "stairs" and e.triangles:
                        tri = e.triangles[0]
                        episodes[-1].mesh_points = np.array([(p.x, p.y, p.z) for p in tri.points])
                        episodes[-1].mesh_indices = np.array(tri.indices, dtype=np.int64).reshape(-1, 3)
            if not episodes:
                continue
            ep = episodes[-1]
            if topic == "/goal":
                arrow = obj.entities[0].arrows[0].pose
                ep.goal = (arrow.position.x, arrow.position.y, _yaw(arrow.orientation))
            elif topic == "/waypoint":
                for e in obj.entities:  # a deletion (the goal observed again) has none
                    arrow = e.arrows[0].pose
                    t = (message.log_time - t0) * 1e-9
                    ep.waypoints.append((t, arrow.position.x, arrow.position.y, _yaw(arrow.orientation)))
            elif topic == "/centerline":
                ep.centerline = np.array([(p.x, p.y, p.z) for p in obj.entities[0].lines[0].points])
            elif topic == "/tf":
                for tf in obj.transforms:
                    if tf.parent_frame_id == "world":
                        ep.tf_t_s.append((message.log_time - t0) * 1e-9)
                        ep.base_xyz.append((tf.translation.x, tf.translation.y, tf.translation.z))
            elif topic == "/eval/step":
                ep.steps.append(obj)
                ep.terrain, ep.level = obj["terrain"], obj["level"]
    return episodes
