#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes the seed corpora fuzz/corpus/{pcd,ply,range_png,detect_range_image}/ (python3 standard library only).

Seeds are small. `ok-*` files are valid and `bad-*` files malformed: io/tests/corpus_test.cpp checks
that the readers agree with the names, so these files are also an independent writer of the formats
(PCD binary_compressed with its own LZF encoder, PNG with zlib). `crash-*` files are inputs that
once crashed a fuzzer; they are added by hand and this script leaves them alone.
Run from anywhere: python3 fuzz/make_seeds.py
"""
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def write(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode("latin1")
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# ---------------------------------------------------------------- LZF (liblzf stream format)
def lzf(data):
    """Greedy LZF: back references to the most recent 3-byte match, literal runs of <= 32."""
    out = bytearray()
    last = {}
    lit = bytearray()
    i, n = 0, len(data)

    def flush():
        nonlocal lit
        while lit:
            chunk, lit = lit[:32], lit[32:]
            out.append(len(chunk) - 1)
            out.extend(chunk)

    while i < n:
        key = data[i:i + 3]
        ref = last.get(key) if len(key) == 3 else None
        if ref is not None and i - ref <= 8192:
            length = 3
            while i + length < n and length < 264 and data[ref + length] == data[i + length]:
                length += 1
            flush()
            off = i - ref - 1
            code = length - 2
            if code < 7:
                out.append((code << 5) | (off >> 8))
            else:
                out.append((7 << 5) | (off >> 8))
                out.append(code - 7)
            out.append(off & 0xFF)
            for k in range(i, i + length):
                last[data[k:k + 3]] = k
            i += length
        else:
            if len(key) == 3:
                last[key] = i
            lit.append(data[i])
            i += 1
    flush()
    return bytes(out)


# ---------------------------------------------------------------- PCD
def pcd_header(fields, sizes, types, counts, width, height, data, viewpoint="0 0 0 1 0 0 0", extra=""):
    return ("# .PCD v0.7 - Point Cloud Data file format\n" + extra + "VERSION 0.7\n"
            f"FIELDS {' '.join(fields)}\nSIZE {' '.join(map(str, sizes))}\nTYPE {' '.join(types)}\n"
            f"COUNT {' '.join(map(str, counts))}\nWIDTH {width}\nHEIGHT {height}\nVIEWPOINT {viewpoint}\n"
            f"POINTS {width * height}\nDATA {data}\n")


def f32(*v):
    return struct.pack("<%df" % len(v), *v)


def organized_points(rows, cols):
    """A small organized scan: a wall at 2 m seen from the origin, a few no-returns."""
    pts = []
    for r in range(rows):
        for c in range(cols):
            az = (c - cols / 2) * 0.2
            el = (r - rows / 2) * 0.15
            if (r * cols + c) % 5 == 3:
                pts.append((math.nan, math.nan, math.nan, 0.0))
                continue
            rng = 2.0 / max(0.2, math.cos(az) * math.cos(el))
            pts.append((rng * math.cos(el) * math.cos(az), rng * math.cos(el) * math.sin(az), rng * math.sin(el), rng))
    return pts


def pcd_seeds():
    t = "pcd"
    pts = organized_points(4, 6)
    xyzr = ["x", "y", "z", "range"]
    # ascii, unorganized, x y z only
    body = "".join("%.6g %.6g %.6g\n" % p[:3] for p in pts[:8])
    write(t, "ok-ascii-unorganized.pcd", pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 8, 1, "ascii") + body)
    # ascii, organized, with range, a pose
    body = "".join("%r %r %r %r\n" % p for p in pts).replace("nan", "nan")
    write(t, "ok-ascii-organized-range.pcd",
          pcd_header(xyzr, [4] * 4, ["F"] * 4, [1] * 4, 6, 4, "ascii", viewpoint="1 2 0.5 0.9238795 0 0 0.3826834") + body)
    # binary, organized
    body = b"".join(f32(*p) for p in pts)
    write(t, "ok-binary-organized.pcd", pcd_header(xyzr, [4] * 4, ["F"] * 4, [1] * 4, 6, 4, "binary").encode() + body)
    # binary_compressed: field-major, LZF with back references
    soa = b"".join(f32(*[p[k] for p in pts]) for k in range(4))
    block = lzf(soa)
    write(t, "ok-binary-compressed.pcd",
          pcd_header(xyzr, [4] * 4, ["F"] * 4, [1] * 4, 6, 4, "binary_compressed").encode()
          + struct.pack("<II", len(block), len(soa)) + block)
    # PCL padding and rgb, F8 z, COUNT 3 normal
    body = b""
    for p in pts[:6]:
        body += struct.pack("<fffdBBBf", 1.0e-38, p[0], p[1], p[2] if not math.isnan(p[2]) else math.nan, 0, 0, 0, 0.0)
    write(t, "ok-pcl-padding.pcd",
          pcd_header(["rgb", "x", "y", "z", "_", "curvature"], [4, 4, 4, 8, 1, 4], ["F", "F", "F", "F", "U", "F"],
                     [1, 1, 1, 1, 3, 1], 6, 1, "binary").encode() + body)
    # The Ouster ROS driver's point layout: x y z _ intensity t reflectivity ring ambient range(mm)
    body = b""
    for i, p in enumerate(pts):
        mm = 0 if math.isnan(p[3]) else int(round(p[3] * 1000))
        body += struct.pack("<ffffFIHHHI".replace("F", "f"), p[0], p[1], p[2], 0.0, 100.0 + i, 1000 * i, 7, i // 6, 3, mm)
    write(t, "ok-ouster-fields.pcd",
          pcd_header(["x", "y", "z", "_", "intensity", "t", "reflectivity", "ring", "ambient", "range"],
                     [4, 4, 4, 1, 4, 4, 2, 2, 2, 4], ["F", "F", "F", "U", "F", "U", "U", "U", "U", "U"],
                     [1, 1, 1, 4, 1, 1, 1, 1, 1, 1], 6, 4, "binary").encode() + body)
    # our own comments
    write(t, "ok-manhole-comments.pcd",
          pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 2, 1, "ascii", viewpoint="1 2 3 1 0 0 0",
                     extra="# manhole timestamp_ns 1700000000000000000\n# manhole pose 1 0 0 1 0 1 0 2 0 0 1 3\n")
          + "1 0 0\n0 1 0\n")
    # malformed
    good = pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 2, 1, "binary").encode() + f32(1, 2, 3, 4, 5, 6)
    write(t, "bad-binary-truncated.pcd", good[:-5])
    write(t, "bad-binary-extra.pcd", good + b"\n")
    write(t, "bad-width-absurd.pcd", pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 1000000000000, 1, "binary"))
    write(t, "bad-width-negative.pcd", pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 2, 1, "ascii").replace(
        "WIDTH 2", "WIDTH -2") + "1 2 3\n4 5 6\n")
    write(t, "bad-count-mismatch.pcd", pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 2, 2, 1, "ascii") + "1 2 3\n4 5 6\n")
    write(t, "bad-viewpoint-nan.pcd",
          pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 2, 1, "ascii", viewpoint="0 0 nan 1 0 0 0") + "1 2 3\n4 5 6\n")
    write(t, "bad-ascii-extra-line.pcd", pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 2, 1, "ascii")
          + "1 2 3\n4 5 6\n7 8 9\n")
    write(t, "bad-no-z.pcd", pcd_header(["x", "y"], [4] * 2, ["F"] * 2, [1] * 2, 2, 1, "ascii") + "1 2\n4 5\n")
    write(t, "bad-compressed-backref.pcd", pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 2, 1,
                                                      "binary_compressed").encode()
          + struct.pack("<II", 4, 24) + b"\x20\x05\x00\x00")
    write(t, "bad-compressed-ratio.pcd", pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 1000, 1000,
                                                    "binary_compressed").encode()
          + struct.pack("<II", 3, 12000000) + b"\xe0\xff\x00")
    write(t, "bad-no-data.pcd", pcd_header(["x", "y", "z"], [4] * 3, ["F"] * 3, [1] * 3, 2, 1, "ascii").replace("DATA ascii\n", ""))


# ---------------------------------------------------------------- PLY
def ply_seeds():
    t = "ply"
    pts = [p[:3] for p in organized_points(2, 5) if not math.isnan(p[0])]
    head = lambda fmt, n, extra="": ("ply\nformat %s 1.0\ncomment seed\nelement vertex %d\nproperty float x\n"
                                     "property float y\nproperty float z\n%send_header\n" % (fmt, n, extra))
    write(t, "ok-ascii.ply", head("ascii", len(pts)) + "".join("%r %r %r\n" % p for p in pts))
    write(t, "ok-binary.ply", head("binary_little_endian", len(pts)).encode() + b"".join(f32(*p) for p in pts))
    # doubles, colours, a list property, faces before and after
    body = struct.pack("<BI", 1, 0)
    for p in pts:
        body += struct.pack("<dBBBBHHdd", p[0], 10, 20, 30, 2, 1, 2, p[1], p[2])
    body += struct.pack("<hh", 0, 1)
    write(t, "ok-double-lists.ply",
          ("ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uchar uint idx\n"
           "element vertex %d\nproperty double x\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
           "property list uint8 ushort tags\nproperty float64 y\nproperty double z\n"
           "element edge 1\nproperty short a\nproperty short b\nend_header\n" % len(pts)).encode() + body)
    write(t, "ok-ascii-faces.ply", head("ascii", 3, "element face 1\nproperty list uchar int vertex_indices\n")
          + "1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n")
    write(t, "bad-big-endian.ply", head("binary_big_endian", 1).encode() + struct.pack(">fff", 1, 2, 3))
    write(t, "bad-truncated.ply", head("binary_little_endian", 3).encode() + f32(1, 2, 3, 4, 5))
    write(t, "bad-nan.ply", head("ascii", 2) + "1 2 3\nnan 5 6\n")
    write(t, "bad-count-absurd.ply", head("binary_little_endian", 4000000000).encode() + f32(1, 2, 3))
    write(t, "bad-count-negative.ply", head("ascii", 2).replace("vertex 2", "vertex -2") + "1 2 3\n")
    write(t, "bad-no-vertex.ply", "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int i\nend_header\n3 0 1 2\n")
    write(t, "bad-extra-data.ply", head("ascii", 1) + "1 2 3\n4 5 6\n")
    write(t, "bad-list-too-long.ply", head("binary_little_endian", 1, "property list uint int tags\n").encode()
          + f32(1, 2, 3) + struct.pack("<I", 4000000000))


# ---------------------------------------------------------------- PNG
def png(width, height, depth, colour, rows, interlace=0, extra_chunks=()):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + r for r in rows)
    out = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, interlace))
    for kind, data in extra_chunks:
        out += chunk(kind, data)
    return out + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


def gray16_rows(w, h, f):
    return [b"".join(struct.pack(">H", f(r, c)) for c in range(w)) for r in range(h)]


def png_seeds():
    t = "range_png"
    rows = gray16_rows(16, 4, lambda r, c: 0 if (r + c) % 7 == 0 else 500 + 250 * c + 1000 * r)
    write(t, "ok-range-16x4.png", png(16, 4, 16, 0, rows))
    write(t, "ok-saturated-and-empty.png", png(3, 2, 16, 0, gray16_rows(3, 2, lambda r, c: [0, 1, 65535][c])))
    write(t, "ok-with-text-chunk.png", png(2, 2, 16, 0, gray16_rows(2, 2, lambda r, c: 1234),
                                           extra_chunks=[(b"tEXt", b"Comment\x00range in mm")]))
    write(t, "bad-8bit.png", png(4, 2, 8, 0, [bytes(range(4))] * 2))
    write(t, "bad-rgb16.png", png(2, 1, 16, 2, [b"\x00\x01" * 6]))
    good = png(16, 4, 16, 0, rows)
    write(t, "bad-truncated.png", good[: len(good) // 2])
    bad_crc = bytearray(good)
    bad_crc[45] ^= 0xFF  # inside the IDAT data: the CRC no longer matches
    write(t, "bad-crc.png", bytes(bad_crc))
    huge = bytearray(good)
    huge[16:24] = struct.pack(">II", 60000, 60000)
    write(t, "bad-huge-ihdr.png", bytes(huge))
    write(t, "bad-not-png.png", b"P5\n2 2\n65535\n" + b"\x00" * 8)


# ---------------------------------------------------------------- detect_range_image
def room_ranges(rows, cols, manhole_at_seam=False):
    """Ranges [m] of the target's uniform rays (row r at 45 - 90 r/(rows-1) deg, column c at azimuth
    180 - 360 c/cols deg) in a box room x in [-3, 2], y in [-2, 2], z in [-1.2, 1.5] with a 0.6 x 0.8 m
    opening in the wall at x = 2 (or at x = -3, across the image seam) into a second room 3 m deep."""
    out = []
    wall, far = (2.0, 5.0) if not manhole_at_seam else (-3.0, -6.0)
    for r in range(rows):
        el = math.radians(45.0 - 90.0 * r / (rows - 1) if rows > 1 else 0.0)
        for c in range(cols):
            az = math.pi - 2.0 * math.pi * c / cols
            d = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
            t = float("inf")
            for axis, lo, hi in ((0, -3.0, 2.0), (1, -2.0, 2.0), (2, -1.2, 1.5)):
                if abs(d[axis]) > 1e-12:
                    t = min(t, (hi if d[axis] > 0 else lo) / d[axis])
            p = [t * k for k in d]
            hit_wall = abs(p[0] - wall) < 1e-6
            if hit_wall and abs(p[1]) < 0.3 and abs(p[2]) < 0.4:
                t = far / d[0]
            out.append(t)
    return out


def detect_input(rows, cols, flags, ranges, mm):
    head = struct.pack("<HHB", rows - 1, cols - 1, flags | (8 if mm else 0))
    if mm:
        return head + b"".join(struct.pack("<H", min(65535, max(0, round(v * 1000)))) for v in ranges)
    return head + b"".join(struct.pack("<f", v) for v in ranges)


def detect_seeds():
    t = "detect_range_image"
    nan, inf = float("nan"), float("inf")
    write(t, "ok-room-manhole-64x512-mm", detect_input(64, 512, 0, room_ranges(64, 512), True))
    write(t, "ok-room-manhole-64x512-points-masked", detect_input(64, 512, 4 | 32, room_ranges(64, 512), True))
    write(t, "ok-room-manhole-seam-64x512-wrap", detect_input(64, 512, 1, room_ranges(64, 512, True), True))
    write(t, "ok-room-manhole-32x256-float-no-wrap", detect_input(32, 256, 2 | 64, room_ranges(32, 256), False))
    write(t, "ok-odd-values-8x8-float", detect_input(8, 8, 0, [nan, inf, -inf, -1.0, 0.0, 1e-30, 3e38, 2.0] * 8, False))
    write(t, "ok-tiled-stripes-128x4096", detect_input(128, 4096, 16, [2.0] * 7 + [5.0] * 3, True))
    write(t, "ok-1x1", detect_input(1, 1, 0, [1.5], False))
    write(t, "ok-half-turn-16x64", detect_input(16, 64, 128 | 16, [1.0, 1.0, 3.0, 3.0, 1.0], False))
    write(t, "bad-no-return-4x4", detect_input(4, 4, 0, [0.0] * 16, False))
    write(t, "bad-short-header", b"\x01\x00\x01")


if __name__ == "__main__":
    detect_seeds()
    pcd_seeds()
    ply_seeds()
    png_seeds()
