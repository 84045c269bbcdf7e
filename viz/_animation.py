"""Meshcat animation whose transform tracks travel as binary float32 arrays.

meshcat's ``Animation`` lowers every keyframe as ``{"time": t, "value": [...]}`` with float64
numbers: about 120 bytes a frame for each animated node. three.js's ``KeyframeTrack.parse``
also takes ``{"times": [...], "values": [...]}``, and meshcat's decoder turns msgpack
extension 0x17 into a ``Float32Array``; position and quaternion tracks are sent that way
(36 bytes a frame and node). Boolean (``visible``) tracks keep meshcat's form: a numeric array
would set ``visible`` to 0/1, which three.js does not treat as hidden.
"""

from __future__ import annotations

import numpy as np
import umsgpack
from meshcat.animation import Animation, AnimationClip, AnimationTrack

#: msgpack extension code meshcat's viewer decodes as a Float32Array.
FLOAT32_EXT = 0x17
_NUMERIC = ("vector3", "quaternion")


def lower_track(track: AnimationTrack) -> dict:
    """The track as three.js JSON: binary times (s) and values for numeric tracks whose
    times stay strictly increasing in float32, meshcat's keyframe list otherwise.
    """
    if track.jstype in _NUMERIC and track.frames:
        times = np.asarray(track.frames, dtype=np.float32)
        if times.size < 2 or np.all(np.diff(times) > 0):
            values = np.asarray(track.values, dtype=np.float32).ravel()
            return {"name": "." + track.name, "type": track.jstype,
                    "times": umsgpack.Ext(FLOAT32_EXT, times.tobytes()),
                    "values": umsgpack.Ext(FLOAT32_EXT, values.tobytes())}
    return track.lower()


def lower_clip(clip: AnimationClip) -> dict:
    return {"fps": clip.fps, "name": str(clip.name),
            "tracks": [lower_track(t) for t in clip.tracks.values()]}


class CompactAnimation(Animation):
    """:class:`meshcat.animation.Animation` with float32 binary transform tracks."""

    __slots__ = ()

    def lower(self):
        return [{"path": path.lower(), "clip": lower_clip(clip)}
                for path, clip in self.clips.items()]
