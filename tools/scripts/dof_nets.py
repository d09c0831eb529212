#!/usr/bin/python3
"""Writes the hand-made nets of the d.o.f. tables (docs/dof.md) into data/nets (or the given folder):
kite_fan_k.obj (k = 3, 5, 6: a regular k-gon of radius 2 split at its edge midpoints into k kites
around a valence-k vertex; each kite has right angles at the midpoints, so it is circular),
kite_fan_5_inverted.obj (its image under the inversion in the sphere with centre (0.3, 0.2, 1.5) and
radius 2; faces reversed, as dupin generate does) and wavy_3x4.obj, wavy_4x6.obj (non-circular
grids; `dupin circularize wavy_MxN.obj -o circularized_wavy_MxN.obj` makes the circular ones).
Usage: dof_nets.py [FOLDER]"""
import math
import os
import sys


def kite_fan(k, r=2.0, invert=None):
    v = [(0.0, 0.0, 0.0)]
    for i in range(k):
        a, b = 2 * math.pi * i / k, 2 * math.pi * (i + 1) / k
        ca, cb = (r * math.cos(a), r * math.sin(a), 0.0), (r * math.cos(b), r * math.sin(b), 0.0)
        v += [ca, tuple(0.5 * (x + y) for x, y in zip(ca, cb))]
    f = [(0, 2 + 2 * ((i + k - 1) % k), 1 + 2 * i, 2 + 2 * i) for i in range(k)]
    if invert:
        c, rr = invert[:3], invert[3]
        w = []
        for p in v:
            d = [p[j] - c[j] for j in range(3)]
            s = rr * rr / sum(x * x for x in d)
            w.append(tuple(c[j] + s * d[j] for j in range(3)))
        v, f = w, [tuple(reversed(q)) for q in f]
    return v, f


def wavy(m, n):
    v = []
    for i in range(m + 1):
        for j in range(n + 1):
            x = j + 0.13 * math.sin(2.1 * i + 0.7 * j)
            y = i + 0.11 * math.cos(1.3 * j - 0.4 * i)
            v.append((x, y, 0.3 * math.sin(0.9 * x) * math.cos(0.7 * y) + 0.05 * i * j))
    f = [(i * (n + 1) + j, i * (n + 1) + j + 1, (i + 1) * (n + 1) + j + 1, (i + 1) * (n + 1) + j)
         for i in range(m) for j in range(n)]
    return v, f


def write(path, v, f, comment):
    with open(path, "w") as out:
        out.write(f"# {comment}\n")
        for p in v:
            out.write("v %.17g %.17g %.17g\n" % p)
        for q in f:
            out.write("f " + " ".join(str(i + 1) for i in q) + "\n")


if __name__ == "__main__":
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..", "data", "nets")
    kite = "kite fan: k kites around a valence-k vertex (circular: right angles at the edge midpoints)"
    for k in (3, 5, 6):
        write(os.path.join(folder, f"kite_fan_{k}.obj"), *kite_fan(k), kite)
    write(os.path.join(folder, "kite_fan_5_inverted.obj"), *kite_fan(5, invert=(0.3, 0.2, 1.5, 2.0)), kite)
    for m, n in ((3, 4), (4, 6)):
        write(os.path.join(folder, f"wavy_{m}x{n}.obj"), *wavy(m, n), "a wavy grid, not circular")
