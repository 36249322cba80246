"""Regenerates data/part.csv and data/part.svg, the bundled irregular non-convex part.

A lobed contour about 90 µm across with a narrow slot (10 µm wide, narrower than a 7 µm
finger's 14 µm diameter, so its walls and floor are unreachable) and a wide, shallow bay
that a finger can still enter. Run: python3 data/make_part.py
"""
import math

def radius(phi):
    return 42.0 * (1 + 0.16 * math.cos(2 * phi) - 0.07 * math.sin(3 * phi) + 0.05 * math.cos(5 * phi + 0.4))

pts = []
slot_at, slot_half, depth = 2.2, 0.12, 16.0   # slot centre angle, half-width (rad), depth (µm)
m = 360
for j in range(m):
    phi = 2 * math.pi * j / m
    if abs(phi - slot_at) < slot_half:
        continue
    pts.append((radius(phi) * math.cos(phi), radius(phi) * math.sin(phi)))
    nxt = 2 * math.pi * (j + 1) / m
    if phi < slot_at - slot_half <= nxt:
        for a, d in [(slot_at - slot_half, 0), (slot_at - slot_half, depth), (slot_at + slot_half, depth), (slot_at + slot_half, 0)]:
            r = radius(a) - d
            pts.append((r * math.cos(a), r * math.sin(a)))

with open("data/part.csv", "w") as f:
    f.write("# bundled irregular part (µm); regenerate with python3 data/make_part.py\nx,y\n")
    for x, y in pts:
        f.write(f"{x:.6f},{y:.6f}\n")
with open("data/part.svg", "w") as f:
    d = "M " + " L ".join(f"{x:.6f} {-y:.6f}" for x, y in pts) + " Z"
    f.write(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="-60 -60 120 120">\n  <path d="{d}" fill="#ccc" stroke="black" stroke-width="0.3"/>\n</svg>\n')
