#!/usr/bin/env python3
"""Closes the inner lips of closed mouths in iBUG 68-point .pts files.

    close_lips.py FILE.pts...
Where a mouth is closed the inner upper and lower lip contours are one line (the iBUG
convention), but dlib's predictor gives whole-pixel points that can sit a pixel apart in either
order, and a lower point a pixel above or left of its upper partner folds the mesh's triangles
over the mouth's opening. Each pair (61,67), (62,66), (63,65) that is crossed (the lower point
above the upper) or within 1.5 px is put at its midpoint. Prints what it moved.
"""
import os
import sys

PAIRS = ((61, 67), (62, 66), (63, 65))


def main():
    for path in sys.argv[1:]:
        lines = open(path).read().splitlines()
        start = lines.index("{") + 1
        pts = [list(map(float, lines[start + i].split())) for i in range(68)]
        moved = []
        for up, lo in PAIRS:
            gap = ((pts[up][0] - pts[lo][0]) ** 2 + (pts[up][1] - pts[lo][1]) ** 2) ** 0.5
            if (pts[lo][1] < pts[up][1] or gap <= 1.5) and gap > 0:
                mid = [(pts[up][0] + pts[lo][0]) / 2, (pts[up][1] + pts[lo][1]) / 2]
                for i in (up, lo):
                    lines[start + i] = "%.1f %.1f" % tuple(mid)
                moved.append("%d/%d %.1f px apart" % (up, lo, gap))
        if moved:
            with open(path + ".tmp", "w") as f:
                f.write("\n".join(lines) + "\n")
            os.replace(path + ".tmp", path)
            print("%s: %s" % (path, "; ".join(moved)))


if __name__ == "__main__":
    main()
