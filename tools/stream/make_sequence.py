#!/usr/bin/env python3
"""Real parameter sequences for the avatar stream's tests and benchmark (docs/avatar-stream.md).

For every photo (with its .pts) in the given folders, in name order: c from `aam project MODEL.aam
PHOTO PTS --json`, and the pose that places MODEL.aamq's reference mean shape on the photo's
landmarks (least-squares similarity, in aamrt::Pose's convention: x' = a dx + b dy + tx,
y' = -b dx + a dy + ty, d = point - anchor; scale = |(a, b)|, rotation = atan2(b, a)).
Writes one frame a line: c_1 .. c_m scale rotation tx ty (the photo's pixels).

    make_sequence.py --aam AAM --aam-model M.aam --aamq M.aamq -o photos.txt data/cootes/train data/cootes/test
"""
import argparse
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from aamq_sections import read_aamq  # noqa: E402


def read_pts(path):
    lines = open(path).read().split("{")[1].split("}")[0].split("\n")
    return [tuple(map(float, l.split())) for l in lines if l.strip()]


def similarity(src, dst):
    n = len(src)
    sx = sum(p[0] for p in src) / n
    sy = sum(p[1] for p in src) / n
    tx = sum(p[0] for p in dst) / n
    ty = sum(p[1] for p in dst) / n
    num_a = num_b = den = 0.0
    for (px, py), (qx, qy) in zip(src, dst):
        dx, dy, X, Y = px - sx, py - sy, qx - tx, qy - ty
        num_a += dx * X + dy * Y
        num_b += dy * X - dx * Y
        den += dx * dx + dy * dy
    a, b = num_a / den, num_b / den
    return a, b, tx - (a * sx + b * sy), ty - (-b * sx + a * sy)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--aam", required=True, help="the aam program")
    ap.add_argument("--aam-model", required=True)
    ap.add_argument("--aamq", required=True)
    ap.add_argument("-o", required=True)
    ap.add_argument("folders", nargs="+")
    args = ap.parse_args()
    q = read_aamq(args.aamq)
    ax, ay = q["anchor"]
    ref = [(x - ax, y - ay) for x, y in q["ref_shape"]]
    photos = sorted(
        (os.path.join(f, n) for f in args.folders for n in os.listdir(f) if n.endswith(".png")),
        key=os.path.basename)
    out = ["# c_1..c_%d scale rotation tx ty: `aam project` of each photo of %s in name order,"
           % (q["modes"], " ".join(args.folders)),
           "# pose: least-squares similarity of the reference mean shape onto the photo's .pts",
           "# (tools/stream/make_sequence.py)"]
    for photo in photos:
        pts = photo[:-4] + ".pts"
        r = json.loads(subprocess.check_output([args.aam, "project", args.aam_model, photo, pts, "--json"]))
        a, b, tx, ty = similarity(ref, read_pts(pts))
        values = list(r["c"]) + [math.hypot(a, b), math.atan2(b, a), tx, ty]
        out.append(" ".join("%.6g" % v for v in values) + "  # " + os.path.basename(photo))
    open(args.o, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
