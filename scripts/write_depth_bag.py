#!/usr/bin/env python3
"""Write depth frames into a ROS 2 bag (MCAP, CDR) that `apf estimate --bag` and `apf run --bag` read.

    python3 scripts/write_depth_bag.py OUT.mcap FRAME.png... [--intrinsics FX,FY,CX,CY]
        [--encoding 16UC1|32FC1] [--depth-topic T] [--info-topic T] [--period SECONDS]
        [--info-size WIDTH,HEIGHT]

Each FRAME is a 16-bit grayscale PNG in millimetres (what `apf render --noise kinect` writes);
with --encoding 32FC1 the frames are stored as float metres (0 becomes NaN, REP 118's "no
reading"). One sensor_msgs/msg/CameraInfo is logged before the first frame. --info-size lets a
test write a camera_info whose size disagrees with the images. Needs `mcap-ros2-support`
(PyPI); the PNGs are decoded here with zlib, so nothing else.
"""

import argparse
import math
import struct
import sys
import zlib

from mcap_ros2.writer import Writer

HEADER = """
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
"""

IMAGE = (
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
    "uint8 is_bigendian\nuint32 step\nuint8[] data\n" + HEADER
)

CAMERA_INFO = (
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
    "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
    "uint32 binning_y\nsensor_msgs/RegionOfInterest roi\n" + HEADER + """
================================================================================
MSG: sensor_msgs/RegionOfInterest
uint32 x_offset
uint32 y_offset
uint32 height
uint32 width
bool do_rectify
"""
)


def read_png16(path):
    """(width, height, row-major millimetres) of a non-interlaced 16-bit grayscale PNG."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if (depth, colour, interlace) != (16, 0, 0):
                sys.exit(f"{path}: not a non-interlaced 16-bit grayscale PNG")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride, bpp = width * 2, 2
    rows, previous = [], bytearray(stride)
    for v in range(height):
        start = v * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1 : start + 1 + stride])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = previous[i]
            c = previous[i - bpp] if i >= bpp else 0
            if kind == 1:
                line[i] = (line[i] + a) & 0xFF
            elif kind == 2:
                line[i] = (line[i] + b) & 0xFF
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 0xFF
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        rows.append(bytes(line))
        previous = line
    values = struct.unpack(f">{width * height}H", b"".join(rows))
    return width, height, values


def header(ns, frame_id):
    return {"stamp": {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}, "frame_id": frame_id}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out")
    parser.add_argument("frames", nargs="+")
    parser.add_argument("--intrinsics", default="525,525,319.5,239.5")
    parser.add_argument("--encoding", default="16UC1", choices=["16UC1", "32FC1", "rgb8"])
    parser.add_argument("--depth-topic", default="/camera/depth/image_raw")
    parser.add_argument("--info-topic", default="/camera/depth/camera_info")
    parser.add_argument("--period", type=float, default=0.1)
    parser.add_argument("--info-size")
    args = parser.parse_args()
    fx, fy, cx, cy = (float(x) for x in args.intrinsics.split(","))
    frame_id = "camera_depth_optical_frame"
    frames = [read_png16(path) for path in args.frames]
    width, height = frames[0][0], frames[0][1]
    info_w, info_h = (int(x) for x in args.info_size.split(",")) if args.info_size else (width, height)
    start = 1_700_000_000_000_000_000
    with open(args.out, "wb") as f:
        writer = Writer(f)
        image_schema = writer.register_msgdef("sensor_msgs/msg/Image", IMAGE)
        info_schema = writer.register_msgdef("sensor_msgs/msg/CameraInfo", CAMERA_INFO)
        info = {
            "header": header(start, frame_id),
            "height": info_h,
            "width": info_w,
            "distortion_model": "plumb_bob",
            "d": [0.0] * 5,
            "k": [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
            "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            "p": [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
            "binning_x": 0,
            "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
        }
        writer.write_message(args.info_topic, info_schema, info, log_time=start, publish_time=start)
        for k, (w, h, values) in enumerate(frames):
            ns = start + int(k * args.period * 1e9)
            if args.encoding == "32FC1":
                metres = [v / 1000.0 if v else math.nan for v in values]
                data, step = struct.pack(f"<{w * h}f", *metres), 4 * w
            elif args.encoding == "16UC1":
                data, step = struct.pack(f"<{w * h}H", *values), 2 * w
            else:  # a colour image on the depth topic, for tests of wrong encodings
                data, step = bytes(3 * w * h), 3 * w
            image = {
                "header": header(ns, frame_id),
                "height": h,
                "width": w,
                "encoding": args.encoding,
                "is_bigendian": 0,
                "step": step,
                "data": data,
            }
            writer.write_message(args.depth_topic, image_schema, image, log_time=ns, publish_time=ns)
        writer.finish()


if __name__ == "__main__":
    main()
