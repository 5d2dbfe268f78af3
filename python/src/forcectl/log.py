"""Reading and writing forcectl run logs (MCAP).

The files are the ones ``forcectl-log`` writes: one channel per signal group
(``/force``, ``/pose``, ``/joints``, ``/controller``, ``/events``), JSON
messages with declared JSON Schemas, so the official ``mcap`` package and
Foxglove read them too. ``LogWriter(path, format="ros2")`` writes a ROS 2 bag
in MCAP instead (``geometry_msgs/msg/WrenchStamped``, ``sensor_msgs/msg/
JointState``, ``geometry_msgs/msg/PoseStamped``, ``forcectl_msgs`` for the
controller and the events; CDR with ``ros2msg`` schemas) for ``rosbags``,
rosbag2 and ROS 2 viewers. ``read_log`` reads both formats into the same
channels.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Union

from ._forcectl import LogWriter, read_log as _read_log
from ._frame import Frame

__all__ = ["Log", "LogChannel", "LogWriter", "read_log"]


class LogChannel(Frame):
    """The messages of one channel: ``time_ns`` (int64, ns), ``time_s`` (s),
    ``sequence`` and one array per message field (per-axis fields as
    ``(messages, axes)`` arrays, NaN-padded to the longest message)."""


class Log:
    """A forcectl log read back.

    Attributes
    ----------
    force, pose, joints, controller, events : LogChannel
        The channels; see the schemas of ``forcectl-log`` for the fields and
        their units (N, N m, m, rad, rad/s, N/rad).
    truncated : bool
        The file ends early (its writer died); everything up to the last
        complete chunk was read.
    foreign_messages : int
        Messages on channels that are not forcectl's (skipped).
    path : str
        The file.
    """

    def __init__(self, raw: Dict[str, Any]) -> None:
        def channel(name: str) -> LogChannel:
            d = dict(raw[name])
            d["time_s"] = d["time_ns"] * 1e-9
            return LogChannel(d)

        self.force = channel("force")
        self.pose = channel("pose")
        self.joints = channel("joints")
        self.controller = channel("controller")
        self.events = channel("events")
        self.truncated: bool = bool(raw["truncated"])
        self.foreign_messages: int = int(raw["foreign_messages"])
        self.path: str = os.fspath(raw["path"])

    def counts(self) -> Dict[str, int]:
        """Messages per topic."""
        return {
            "/force": len(self.force.time_ns),
            "/pose": len(self.pose.time_ns),
            "/joints": len(self.joints.time_ns),
            "/controller": len(self.controller.time_ns),
            "/events": len(self.events.time_ns),
        }

    def __repr__(self) -> str:
        counts = ", ".join(f"{k}={v}" for k, v in self.counts().items())
        return f"Log({self.path!r}, {counts}{', truncated' if self.truncated else ''})"


def read_log(path: Union[str, "os.PathLike[str]"]) -> Log:
    """Reads a forcectl MCAP log, in the json or the ros2 format.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    Log
        Every channel as named NumPy arrays.

    Raises
    ------
    LogError
        The file cannot be opened, is not MCAP, or one of its forcectl
        channels holds something else than forcectl writes. A file that merely
        ends early is read up to its last complete chunk (``Log.truncated``).
    """
    return Log(_read_log(path))
