"""Reads a `toponav run --mcap` bag with the Python `mcap` and
`mcap-ros2-support` packages and checks it against the expectations the
Rust test wrote: the ros2 profile, a ros2msg schema per channel, the
message count per topic, and the first LaserScan decoded equal to the
simulator's first scan.

    python mcap_readback.py BAG.mcap EXPECT.json
"""
import json
import math
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

SCHEMAS = {
    "/scan": "sensor_msgs/msg/LaserScan",
    "/odom": "nav_msgs/msg/Odometry",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/toponav/graph": "visualization_msgs/msg/MarkerArray",
    "/toponav/subgoal": "geometry_msgs/msg/PointStamped",
    "/camera/image_raw": "sensor_msgs/msg/Image",
}


def main(bag, expect_path):
    expect = json.load(open(expect_path))
    with open(bag, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        counts = {}
        for cid, ch in summary.channels.items():
            schema = summary.schemas[ch.schema_id]
            assert schema.encoding == "ros2msg", schema.encoding
            assert schema.name == SCHEMAS[ch.topic], (ch.topic, schema.name)
            counts[ch.topic] = summary.statistics.channel_message_counts[cid]
        assert counts == expect["counts"], (counts, expect["counts"])
        decoded = {}
        for _, channel, _, msg in reader.iter_decoded_messages():
            decoded.setdefault(channel.topic, msg)
        scan = decoded["/scan"]
        want = [float(r) for r in expect["first_scan_ranges"]]
        assert scan.header.frame_id == "laser"
        assert len(scan.ranges) == len(want)
        for a, b in zip(scan.ranges, want):
            assert a == b or (math.isnan(a) and math.isnan(b)), (a, b)
        graph = decoded["/toponav/graph"]
        assert graph.markers[0].ns == "toponav"
        tf = decoded["/tf"].transforms[0]
        assert (tf.header.frame_id, tf.child_frame_id) == ("odom", "base_link")
        print("mcap read-back ok:", counts)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
