#!/usr/bin/env python3
"""Moves points of an iBUG .pts file to where they were seen in a draw.cpp picture.

    move_points.py FILE.pts BOX_X BOX_Y SCALE I:U,V [I:U,V ...]
puts point I (0-based) at the photo position of picture pixel (U, V), for the picture draw.cpp
wrote with that box and scale; prints each move in photo pixels. Replaces the file atomically.
"""
import os
import sys


def main():
    path, bx, by, scale = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    lines = open(path).read().splitlines()
    start = lines.index("{") + 1
    for move in sys.argv[5:]:
        i, uv = move.split(":")
        u, v = map(float, uv.split(","))
        x, y = bx + (u + 0.5) / scale - 0.5, by + (v + 0.5) / scale - 0.5
        ox, oy = map(float, lines[start + int(i)].split())
        lines[start + int(i)] = "%.1f %.1f" % (x, y)
        print("%s: point %s %.1f,%.1f -> %.1f,%.1f (%.1f px)" % (path, i, ox, oy, x, y, ((x - ox) ** 2 + (y - oy) ** 2) ** 0.5))
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(path + ".tmp", path)


if __name__ == "__main__":
    main()
