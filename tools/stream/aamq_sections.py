"""Reads the few .aamq fields the stream scripts need (docs/aamq-format.md): mode sds, the
reference mean shape and the anchor."""
import struct


def read_aamq(path):
    data = open(path, "rb").read()
    count = struct.unpack_from("<I", data, 24)[0]
    modes = struct.unpack_from("<I", data, 44)[0]
    points = struct.unpack_from("<I", data, 36)[0]
    anchor = struct.unpack_from("<ff", data, 92)
    sections = {}
    for i in range(count):
        sid, offset, size, _ = struct.unpack_from("<IIII", data, 256 + 16 * i)
        sections[sid] = (offset, size)
    off, _ = sections[1]
    sd = list(struct.unpack_from("<%df" % modes, data, off))
    off, _ = sections[9]
    ref = struct.unpack_from("<%df" % (2 * points), data, off)
    ref = [(ref[2 * i], ref[2 * i + 1]) for i in range(points)]
    return {"modes": modes, "sd": sd, "ref_shape": ref, "anchor": anchor}
