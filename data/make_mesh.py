#!/usr/bin/env python3
"""Write data/peanut.obj, the bundled non-convex solid (issue 10): a star-shaped peanut about
30 µm long, r(θ, φ) = 10·(1 + 0.45·cos 2θ + 0.08·sin θ·cos 3φ) µm in spherical coordinates
(θ from the +z axis). Its waist is concave, so fingers much larger than its curvature there
cannot reach it. A closed UV mesh, triangles counter-clockwise seen from outside, with no
third-party modules. Run: python3 data/make_mesh.py
"""
import math
import pathlib

ROWS, COLS = 40, 80


def radius(theta, phi):
    return 10.0 * (1 + 0.45 * math.cos(2 * theta) + 0.08 * math.sin(theta) * math.cos(3 * phi))


def point(theta, phi):
    r = radius(theta, phi)
    return (r * math.sin(theta) * math.cos(phi), r * math.sin(theta) * math.sin(phi), r * math.cos(theta))


def main():
    verts = [point(0.0, 0.0)]
    for i in range(1, ROWS):
        theta = math.pi * i / ROWS
        verts += [point(theta, 2 * math.pi * j / COLS) for j in range(COLS)]
    verts.append(point(math.pi, 0.0))
    ring = lambda i, j: 2 + (i - 1) * COLS + j % COLS  # OBJ indices start at 1
    bottom = len(verts)
    faces = []
    for j in range(COLS):
        faces.append((1, ring(1, j), ring(1, j + 1)))
        faces.append((ring(ROWS - 1, j + 1), ring(ROWS - 1, j), bottom))
        for i in range(1, ROWS - 1):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)
            faces += [(a, d, c), (a, c, b)]
    lines = ["# peanut.obj: made by data/make_mesh.py; units µm"]
    lines += ["v %.6f %.6f %.6f" % v for v in verts]
    lines += ["f %d %d %d" % f for f in faces]
    pathlib.Path(__file__).with_name("peanut.obj").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
