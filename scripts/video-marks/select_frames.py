#!/usr/bin/env python3
"""Picks the frames to mark from dlib's proposals on every STEP-th frame of a video.

Each candidate frame (c_00001.png = frame 0, c_00002.png = frame STEP, ...) is described by its
head pose and expression, measured on its proposed points: yaw (nose tip against the jaw's
middle), pitch (nose tip between the eye line and the chin), roll (the eye line's angle), mouth
opening, eye opening, and the face's position and size in the frame. The training frames are
picked by farthest-point sampling in that space (standardised), so they cover the video's
extremes; the held-out frames are one per tenth of the video, far from every training frame,
each the most unlike the ones picked before it.

    select_frames.py CANDIDATE_DIR STEP TOTAL_FRAMES [N_TRAIN] [N_HELDOUT]
prints "train I1 I2 ..." and "heldout J1 J2 ..." (0-based frame indices) and a table of features.
"""
import glob
import math
import os
import sys


def read_pts(path):
    with open(path) as f:
        body = f.read().split("{")[1].split("}")[0]
    return [tuple(map(float, line.split())) for line in body.strip().splitlines()]


def features(p):
    def dist(a, b):
        return math.hypot(p[a][0] - p[b][0], p[a][1] - p[b][1])

    width = dist(0, 16)
    mid_x = (p[0][0] + p[16][0]) / 2
    eye_y = (p[36][1] + p[45][1]) / 2
    yaw = (p[30][0] - mid_x) / width
    pitch = (p[30][1] - eye_y) / (p[8][1] - eye_y)
    roll = math.atan2(p[45][1] - p[36][1], p[45][0] - p[36][0])
    mouth = dist(62, 66) / width
    eyes = (dist(37, 41) + dist(38, 40) + dist(43, 47) + dist(44, 46)) / (2 * (dist(36, 39) + dist(42, 45)))
    cx = sum(q[0] for q in p) / len(p)
    cy = sum(q[1] for q in p) / len(p)
    return [yaw, pitch, roll, mouth, eyes, cx / 100, cy / 100, width / 100]


# Pose and expression matter most; where the face is in the frame matters a little.
WEIGHTS = [1.5, 1.5, 1.0, 1.5, 1.2, 0.4, 0.4, 0.4]


def main():
    folder, step, total = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    n_train = int(sys.argv[4]) if len(sys.argv) > 4 else 18
    n_heldout = int(sys.argv[5]) if len(sys.argv) > 5 else 10
    frames, feats = [], []
    for path in sorted(glob.glob(os.path.join(folder, "c_*.pts"))):
        k = int(os.path.basename(path)[2:7])
        frames.append((k - 1) * step)
        feats.append(features(read_pts(path)))
    dims = len(feats[0])
    mean = [sum(f[d] for f in feats) / len(feats) for d in range(dims)]
    sd = [math.sqrt(sum((f[d] - mean[d]) ** 2 for f in feats) / len(feats)) or 1 for d in range(dims)]
    z = [[WEIGHTS[d] * (f[d] - mean[d]) / sd[d] for d in range(dims)] for f in feats]

    def fdist(i, j):
        return math.sqrt(sum((z[i][d] - z[j][d]) ** 2 for d in range(dims)))

    # Start from the most ordinary frame, then add the frame farthest from all picked so far,
    # at least a second (25 frames) from any picked frame so two picks are not the same moment.
    min_gap = 25
    start = min(range(len(z)), key=lambda i: sum(v * v for v in z[i]))
    train = [start]
    while len(train) < n_train:
        best = max((i for i in range(len(z)) if all(abs(frames[i] - frames[t]) >= min_gap for t in train)),
                   key=lambda i: min(fdist(i, t) for t in train))
        train.append(best)
    heldout = []
    for s in range(n_heldout):
        lo, hi = total * s // n_heldout, total * (s + 1) // n_heldout
        pool = [i for i in range(len(z)) if lo <= frames[i] < hi
                and all(abs(frames[i] - frames[t]) >= 12 for t in train)]
        picked = train + heldout
        heldout.append(max(pool, key=lambda i: min(fdist(i, t) for t in picked)))
    print("train", " ".join(str(frames[i]) for i in sorted(train, key=lambda i: frames[i])))
    print("heldout", " ".join(str(frames[i]) for i in sorted(heldout, key=lambda i: frames[i])))
    print("# frame  set      yaw   pitch  roll  mouth  eyes")
    for i in sorted(train + heldout, key=lambda i: frames[i]):
        f = feats[i]
        print("%7d  %-7s %6.3f %6.3f %6.3f %6.3f %6.3f" % (frames[i], "train" if i in train else "heldout", *f[:5]))
    print("# range  yaw %.3f..%.3f pitch %.3f..%.3f roll %.3f..%.3f mouth %.3f..%.3f eyes %.3f..%.3f" % tuple(
        v for d in range(5) for v in (min(f[d] for f in feats), max(f[d] for f in feats))))


if __name__ == "__main__":
    main()
