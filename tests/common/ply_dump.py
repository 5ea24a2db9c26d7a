#!/usr/bin/python3
"""Reads a PLY file with meshio (Debian's python3-meshio, an independent
reader) and prints what it read, for tests/check_outputs.cpp:
    vertices N
    properties x y z [red green blue] [quality]
then one line per vertex, floats (x y z quality) as %.9g of their float32 value (exact),
integers as integers, NaN as nan.

meshio 7.0's binary reader maps the PLY type uchar to numpy's signed int8
(nschloe/meshio pull request #1320, unmerged), so values above 127 come back
negative; its ASCII reader gets them right. The files we check declare no
signed char property, so an int8 array here is a uchar one and is viewed as
uint8 (the same bits)."""
import sys

import meshio
import numpy as np


def main():
    m = meshio.read(sys.argv[1], file_format="ply")
    pts = np.asarray(m.points, dtype=np.float32)
    names = ["x", "y", "z"]
    cols = [pts[:, 0], pts[:, 1], pts[:, 2]]
    for key in ("red", "green", "blue", "quality"):
        if key in m.point_data:
            names.append(key)
            a = np.asarray(m.point_data[key])
            if a.dtype == np.int8:
                a = a.view(np.uint8)
            cols.append(a)
    out = sys.stdout
    out.write("vertices %d\n" % len(pts))
    out.write("properties %s\n" % " ".join(names))
    for i in range(len(pts)):
        row = []
        for j, c in enumerate(cols):
            v = c[i]
            row.append("%.9g" % float(np.float32(v)) if j < 3 or names[j] == "quality" else "%d" % int(v))
        out.write(" ".join(row) + "\n")


if __name__ == "__main__":
    main()
