#!/usr/bin/env python3
"""Interop peer for toponav-ros2 written against Eclipse Cyclone DDS (PyPI
`cyclonedds`), a DDS implementation independent of RustDDS.

It plays a robot: publishes sensor_msgs/LaserScan on rt/scan,
nav_msgs/Odometry on rt/odom and a geometry_msgs/PoseStamped goal on
rt/goal_pose (ROS 2 topic and type names, IDL layouts of the .msg files),
and reads geometry_msgs/Twist on rt/cmd_vel. It asserts that the node sends
non-zero commands while scans flow, and zero commands once the scans stop
(the node's staleness rule). It also decodes the node's
visualization_msgs/MarkerArray on rt/toponav/graph (Jazzy Marker layout)
and checks the goal marker. One malformed scan is sent on the way; the
node must drop it and keep going.

Cyclone is configured for this machine only: interface 127.0.0.1,
multicast off, unicast discovery to the peer 127.0.0.1.

With --node BIN it starts `BIN node` itself (on the same domain) and stops
it with SIGTERM at the end, checking that it exits 0 and that it reported
the malformed scan; the Rust test runs the pair inside a private network
namespace (`unshare --net`, only `lo`) where it can.

Cyclone's interface enumeration (ddsrt_getifaddrs) sends one 16-byte probe
to 239.255.0.1 on `lo` at start-up to learn whether loopback multicast
works, whatever the configuration; in the private namespace even that
cannot leave the namespace's loopback.

Usage: peer.py --domain N [--node BIN] [--drive-s 8] [--stale-s 3]
Prints one JSON line with what it saw; exit status 0 when the checks pass.
"""
import argparse
import json
import math
import os
import signal
import subprocess
import sys
import time

LOOPBACK_ONLY = (
    "<CycloneDDS><Domain Id='any'>"
    "<General><Interfaces><NetworkInterface address='127.0.0.1' multicast='false'/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast>"
    "<EnableMulticastLoopback>false</EnableMulticastLoopback></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
    "<Peers><Peer address='127.0.0.1'/></Peers></Discovery>"
    "</Domain></CycloneDDS>"
)
os.environ["CYCLONEDDS_URI"] = LOOPBACK_ONLY

from dataclasses import dataclass, field  # noqa: E402

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import array, float32, float64, int32, sequence, uint8, uint32  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402


# --- IDL mirrors of the ROS 2 messages (field order = .msg order) -------
@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class LaserScan(IdlStruct, typename="sensor_msgs::msg::dds_::LaserScan_"):
    header: Header = field(default_factory=Header)
    angle_min: float32 = 0.0
    angle_max: float32 = 0.0
    angle_increment: float32 = 0.0
    time_increment: float32 = 0.0
    scan_time: float32 = 0.0
    range_min: float32 = 0.0
    range_max: float32 = 0.0
    ranges: sequence[float32] = field(default_factory=list)
    intensities: sequence[float32] = field(default_factory=list)


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
class PoseWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose = field(default_factory=Pose)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
class TwistWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    twist: Twist = field(default_factory=Twist)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@dataclass
class Odometry(IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)


@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@dataclass
class Duration(IdlStruct, typename="builtin_interfaces::msg::dds_::Duration_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class ColorRGBA(IdlStruct, typename="std_msgs::msg::dds_::ColorRGBA_"):
    r: float32 = 0.0
    g: float32 = 0.0
    b: float32 = 0.0
    a: float32 = 0.0


@dataclass
class CompressedImage(IdlStruct, typename="sensor_msgs::msg::dds_::CompressedImage_"):
    header: Header = field(default_factory=Header)
    format: str = ""
    data: sequence[uint8] = field(default_factory=list)


@dataclass
class UVCoordinate(IdlStruct, typename="visualization_msgs::msg::dds_::UVCoordinate_"):
    u: float32 = 0.0
    v: float32 = 0.0


@dataclass
class MeshFile(IdlStruct, typename="visualization_msgs::msg::dds_::MeshFile_"):
    filename: str = ""
    data: sequence[uint8] = field(default_factory=list)


@dataclass
class Marker(IdlStruct, typename="visualization_msgs::msg::dds_::Marker_"):
    """Jazzy layout (texture and mesh_file fields since Iron)."""
    header: Header = field(default_factory=Header)
    ns: str = ""
    id: int32 = 0
    type: int32 = 0
    action: int32 = 0
    pose: Pose = field(default_factory=Pose)
    scale: Vector3 = field(default_factory=Vector3)
    color: ColorRGBA = field(default_factory=ColorRGBA)
    lifetime: Duration = field(default_factory=Duration)
    frame_locked: bool = False
    points: sequence[Point] = field(default_factory=list)
    colors: sequence[ColorRGBA] = field(default_factory=list)
    texture_resource: str = ""
    texture: CompressedImage = field(default_factory=CompressedImage)
    uv_coordinates: sequence[UVCoordinate] = field(default_factory=list)
    text: str = ""
    mesh_resource: str = ""
    mesh_file: MeshFile = field(default_factory=MeshFile)
    mesh_use_embedded_materials: bool = False


@dataclass
class MarkerArray(IdlStruct, typename="visualization_msgs::msg::dds_::MarkerArray_"):
    markers: sequence[Marker] = field(default_factory=list)


def stamp(t):
    sec = int(math.floor(t))
    return Time(sec=sec, nanosec=int((t - sec) * 1e9))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--drive-s", type=float, default=8.0)
    ap.add_argument("--stale-s", type=float, default=3.0)
    ap.add_argument("--rate-hz", type=float, default=10.0)
    ap.add_argument("--node", help="toponav-ros2 binary to start and check")
    ap.add_argument("--method", default="dwa")
    a = ap.parse_args()

    node = None
    if a.node:
        node = subprocess.Popen(
            [a.node, "node", "--domain-id", str(a.domain), "--method", a.method, "--no-camera"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    # ROS 2 (rmw_cyclonedds) puts plain XCDR1 on the wire, as RustDDS does.
    xcdr1 = Policy.DataRepresentation(use_cdrv0_representation=True)
    out_qos = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
                  Policy.History.KeepLast(5), xcdr1)
    in_qos = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(50), xcdr1)

    dp = DomainParticipant(a.domain)
    w_scan = DataWriter(dp, Topic(dp, "rt/scan", LaserScan), qos=out_qos)
    w_odom = DataWriter(dp, Topic(dp, "rt/odom", Odometry), qos=out_qos)
    w_goal = DataWriter(dp, Topic(dp, "rt/goal_pose", PoseStamped), qos=out_qos)
    r_cmd = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist), qos=in_qos)
    graph_qos = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
                    Policy.History.KeepLast(5), xcdr1)
    r_graph = DataReader(dp, Topic(dp, "rt/toponav/graph", MarkerArray), qos=graph_qos)

    n = 360
    inc = 2.0 * math.pi / n
    period = 1.0 / a.rate_hz
    t_start = time.time()
    t_stop_scans = t_start + a.drive_s
    t_end = t_stop_scans + a.stale_s
    seen = {"nonzero_while_scanning": 0, "zero_while_scanning": 0,
            "nonzero_after_stop": 0, "zero_after_stop": 0,
            "first_zero_after_stop_s": None, "last_after_stop": None,
            "max_v": 0.0, "malformed_sent": False, "graphs": 0, "graph_goal": None}
    last_goal = 0.0
    while True:
        now = time.time()
        if now >= t_end:
            break
        scanning = now < t_stop_scans
        h = lambda frame: Header(stamp=stamp(now), frame_id=frame)  # noqa: E731
        if scanning:
            scan = LaserScan(header=h("laser"), angle_min=-math.pi,
                             angle_max=-math.pi + (n - 1) * inc, angle_increment=inc,
                             scan_time=period, range_min=0.1, range_max=30.0,
                             ranges=[math.inf] * n)
            if not seen["malformed_sent"] and now - t_start > 2.0:
                # Wrong array length for its angles: must be dropped.
                scan.ranges = [math.inf] * 100
                seen["malformed_sent"] = True
            w_scan.write(scan)
        odom = Odometry(header=h("odom"), child_frame_id="base_link")
        w_odom.write(odom)
        if now - last_goal > 1.0:
            w_goal.write(PoseStamped(header=h("odom"),
                                     pose=Pose(position=Point(x=5.0, y=1.0))))
            last_goal = now
        for s in r_cmd.take(N=50):
            v, w = s.linear.x, s.angular.z
            nonzero = abs(v) > 1e-9 or abs(w) > 1e-9
            seen["max_v"] = max(seen["max_v"], v)
            if scanning:
                seen["nonzero_while_scanning" if nonzero else "zero_while_scanning"] += 1
            else:
                seen["nonzero_after_stop" if nonzero else "zero_after_stop"] += 1
                seen["last_after_stop"] = [v, w]
                if not nonzero and seen["first_zero_after_stop_s"] is None:
                    seen["first_zero_after_stop_s"] = round(now - t_stop_scans, 3)
        for g in r_graph.take(N=10):
            seen["graphs"] += 1
            goal = [m for m in g.markers if m.id == 3 and m.ns == "toponav"]
            if goal:
                p = goal[0].pose.position
                seen["graph_goal"] = [p.x, p.y, goal[0].header.frame_id]
        time.sleep(max(0.0, period - (time.time() - now)))

    ok = (seen["nonzero_while_scanning"] >= 3
          and seen["zero_after_stop"] >= 1
          and seen["last_after_stop"] == [0.0, 0.0]
          and seen["first_zero_after_stop_s"] is not None
          and seen["first_zero_after_stop_s"] <= 1.5
          and seen["graphs"] >= 1
          and seen["graph_goal"] == [5.0, 1.0, "odom"])
    if node is not None:
        node.send_signal(signal.SIGTERM)
        try:
            _, err = node.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            node.kill()
            _, err = node.communicate()
        seen["node_exit"] = node.returncode
        seen["node_dropped_malformed"] = "dropped a malformed LaserScan" in err
        ok = ok and node.returncode == 0 and seen["node_dropped_malformed"]
        if not ok:
            sys.stderr.write(err)
    seen["ok"] = ok
    print(json.dumps(seen), flush=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
