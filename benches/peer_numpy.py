#!/usr/bin/env python3
"""Peer comparison for |M3| without adhesion (w_ext = 0): the job as users would otherwise write it.

1. Vectorised numpy: every feasible triple, "origin in the convex hull of the six edge wrenches"
   by Carathéodory (some tetrahedron contains the origin), signs in f64, no tolerance handling.
2. One scipy LP per tuple (linprog, HiGHS): the per-grasp-solver style of grasp toolkits.

Both run for a time budget on a spread-out sample and report tuples/s; compare with
    gaitmap bench --contacts CONTACTS.csv --fingers 3 --mu MU --radius R --maps M3 --backends cpu,reference
Usage: python3 benches/peer_numpy.py CONTACTS.csv MU RADIUS [--seconds S] [--lp-n N]
"""
import argparse, itertools, time
import numpy as np


def load(path):
    rows = [l for l in open(path) if l.strip() and not l.startswith("#")]
    head = [h.strip() for h in rows[0].split(",")]
    data = np.array([[float(v) for v in r.split(",")] for r in rows[1:]])
    col = {h: data[:, i] for i, h in enumerate(head)}
    reach = col.get("reachable", np.ones(len(data))) > 0.5
    return np.stack([col["x"], col["y"]], 1), np.stack([col["nx"], col["ny"]], 1), reach


def edge_wrenches(p, nu, mu):
    q = np.roll(p, -1, 0)
    cr = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    a = cr.sum()
    o = np.array([((p[:, 0] + q[:, 0]) * cr).sum(), ((p[:, 1] + q[:, 1]) * cr).sum()]) / (3 * a)
    L = np.linalg.norm(p - o, axis=1).max()
    n, t = -nu, np.stack([-nu[:, 1], nu[:, 0]], 1)
    out = []
    for s in (1.0, -1.0):
        f = n + s * mu * t
        r = p - o
        w = np.stack([f[:, 0], f[:, 1], (r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]) / L], 1)
        out.append(w / np.linalg.norm(w, axis=1, keepdims=True))
    return np.stack(out, 1)  # (N, 2, 3)


def compat(p, nu, reach, r):
    c = p + r * nu
    d2 = ((c[:, None, :] - c[None, :, :]) ** 2).sum(-1)
    ok = (d2 >= 4 * r * r * (1 - 1e-12)) & reach[:, None] & reach[None, :]
    np.fill_diagonal(ok, False)
    return ok


TETRAS = list(itertools.combinations(range(6), 4))


def members_numpy(W, ok, i3):
    """Members of M3 among the triples (i1 < i2 < i3) for one i3."""
    i1, i2 = np.triu_indices(i3, 1)
    keep = ok[i1, i2] & ok[i1, i3] & ok[i2, i3]
    i1, i2 = i1[keep], i2[keep]
    P = np.concatenate([W[i1], W[i2], np.broadcast_to(W[i3], (len(i1), 2, 3))], 1)  # (T, 6, 3)
    # All 20 triple determinants a · (b × c) at once, then the 15 tetrahedron sign tests.
    D = {}
    for a, b, c in itertools.combinations(range(6), 3):
        D[a, b, c] = np.einsum("ij,ij->i", P[:, a], np.cross(P[:, b], P[:, c]))
    inside = np.zeros(len(i1), bool)
    for a, b, c, d in TETRAS:
        v = np.stack([D[b, c, d], -D[a, c, d], D[a, b, d], -D[a, b, c]], 1)
        inside |= (v >= 0).all(1) | (v <= 0).all(1)
    return inside.sum(), i3 * (i3 - 1) // 2


def spread(n):
    step = max(1, round(n / 1.618))
    while np.gcd(step, n) != 1:
        step += 1
    return [(i * step) % n for i in range(n)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("contacts"); ap.add_argument("mu", type=float); ap.add_argument("radius", type=float)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--lp-n", type=int, default=40, help="contacts for the LP run (every N-th contact)")
    a = ap.parse_args()
    p, nu, reach = load(a.contacts)
    W, ok = edge_wrenches(p, nu, a.mu), compat(p, nu, reach, a.radius)
    n = len(p)
    t0, members, tuples = time.perf_counter(), 0, 0
    for i3 in spread(n):
        if i3 < 2:
            continue
        m, t = members_numpy(W, ok, i3)
        members, tuples = members + m, tuples + t
        if time.perf_counter() - t0 > a.seconds:
            break
    dt = time.perf_counter() - t0
    total = n * (n - 1) * (n - 2) // 6
    print(f"numpy  N={n}: {tuples / dt:.3e} tuples/s ({100 * tuples / total:.1f}% of C(N,3) in {dt:.1f} s, {members} members seen)")

    from scipy.optimize import linprog
    idx = np.linspace(0, n, a.lp_n, endpoint=False).astype(int)
    t0, members, tuples = time.perf_counter(), 0, 0
    for tri in itertools.combinations(idx, 3):
        tuples += 1
        if not (ok[tri[0], tri[1]] and ok[tri[0], tri[2]] and ok[tri[1], tri[2]]):
            continue
        A = np.concatenate([W[list(tri)].reshape(6, 3).T, np.ones((1, 6))])
        res = linprog(np.zeros(6), A_eq=A, b_eq=[0, 0, 0, 1], bounds=(0, None), method="highs")
        members += res.status == 0
        if time.perf_counter() - t0 > a.seconds:
            break
    dt = time.perf_counter() - t0
    print(f"scipy LP per tuple (N={a.lp_n} subset): {tuples / dt:.3e} tuples/s ({tuples} tuples, {members} members)")


if __name__ == "__main__":
    main()
