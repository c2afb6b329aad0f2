#!/usr/bin/env python3
"""Clip lengths that a stream copy can cut exactly.

    clean_cuts.py VIDEO START_FRAME MIN_FRAMES MAX_FRAMES
prints each N in the range for which the first N packets (decode order) from START_FRAME, a key
frame, hold exactly display frames START..START+N-1. With B-frames the packets come out of
display order, so `ffmpeg -c copy -frames:v N` at other lengths drops a B-frame and keeps a later
P-frame instead (tried: 70 of 72 frames matched).
"""
import subprocess, sys
video, start, lo, hi = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
out = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v", "-show_entries", "packet=pts", "-of", "csv=p=0", video], capture_output=True, text=True).stdout.split()
pts = [int(x) for x in out]
order = sorted(pts)
rank = {p: i for i, p in enumerate(order)}
idx = [rank[p] for p in pts]  # display index of each packet in decode order
first = idx.index(start)
for n in range(lo, hi + 1):
    if sorted(idx[first:first + n]) == list(range(start, start + n)):
        print(n)
