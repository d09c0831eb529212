#!/usr/bin/python3
"""Reference implementation of dupin's circularization with scipy.optimize.least_squares.

The same target functional as src/cas/circularize.cpp, in the same normalized units:
  * one auxiliary circle per face (centre c, radius r, axis n); per vertex of the face the
    residuals n̂·(v − c) and ‖v − c‖ − r, in median-edge units (scipy has no manifolds: n is free
    and normalized inside, with the gauge residual ‖n‖ − 1);
  * closeness w_c·(v − anchor), fairness w_f·(u − 2v + w) along flow lines (grid rows and columns),
    edge safeguard 3·(1 − ℓ/a)² below a = min(0.2 median edge, input length);
  * the same schedule: round 0 with f_Δ (0.3) and closeness to the input (1); then f_Δ dropped,
    closeness re-anchored at the vertices reached, its weight 1e-2 and ×1e-2 per round.
One least_squares call per round: method 'trf', tr_solver 'lsmr', analytic sparse Jacobian.

Input: an OBJ written by dupin_bench_circularize (a grid of n×n vertices, row-major quads).
Output: a CSV of (seconds, max circularity) at every Jacobian evaluation (trf evaluates the
Jacobian once per accepted step), the time spent measuring excluded, and a summary line.

Usage: circularize_scipy.py INPUT.obj OUT.csv [--budget SECONDS] [--rounds 9] [--max-nfev 20] [--ftol 1e-8]
"""
import argparse
import sys
import time

import numpy as np
import scipy
import scipy.sparse as sp
from scipy.optimize import least_squares


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                verts.append([float(x) for x in t[1:4]])
            elif t[0] == "f":
                faces.append([int(x.split("/")[0]) - 1 for x in t[1:]])
    return np.array(verts), np.array(faces, dtype=np.int64)


def unique_edges(faces):
    e = np.concatenate([np.stack([faces[:, i], faces[:, (i + 1) % 4]], 1) for i in range(4)])
    e.sort(axis=1)
    return np.unique(e, axis=0)


def grid_triples(faces, nv):
    """Consecutive vertex triples along the flow lines of a quad grid, found combinatorially: at a
    vertex, the edge opposite to an incoming edge is the one sharing no face with it."""
    nbr = [set() for _ in range(nv)]
    face_of_edge = {}
    for fi, q in enumerate(faces):
        for i in range(4):
            a, b = int(q[i]), int(q[(i + 1) % 4])
            nbr[a].add(b)
            nbr[b].add(a)
            face_of_edge.setdefault((min(a, b), max(a, b)), set()).add(fi)
    triples = set()
    for v in range(nv):
        ns = sorted(nbr[v])
        for i, u in enumerate(ns):
            for w in ns[i + 1:]:
                fu = face_of_edge[(min(u, v), max(u, v))]
                fw = face_of_edge[(min(w, v), max(w, v))]
                straight = not (fu & fw) and (len(ns) == 4 or (len(ns) == 3 and len(fu) == 1 and len(fw) == 1))
                if straight:
                    triples.add((u, v, w))
    return np.array(sorted(triples), dtype=np.int64).reshape(-1, 3)


def max_circularity(X, faces, diag):
    """Max over faces and vertices of the distance from the circle through the other three, over
    the bounding-box diagonal (GEOMETRY.md "Measures"; collinear triples use the line)."""
    P = X[faces]  # F×4×3
    worst = np.zeros(len(faces))
    for k in range(4):
        o = [i for i in range(4) if i != k]
        a, b, c, d = P[:, o[0]], P[:, o[1]], P[:, o[2]], P[:, k]
        u, v = b - a, c - a
        w = np.cross(u, v)
        w2 = np.einsum("ij,ij->i", w, w)
        off = np.cross(np.einsum("ij,ij->i", u, u)[:, None] * v - np.einsum("ij,ij->i", v, v)[:, None] * u, w)
        off /= 2 * np.maximum(w2, 1e-300)[:, None]
        centre, radius = a + off, np.linalg.norm(off, axis=1)
        n = w / np.sqrt(np.maximum(w2, 1e-300))[:, None]
        q = d - centre
        h = np.einsum("ij,ij->i", q, n)
        rho = np.linalg.norm(q - h[:, None] * n, axis=1)
        worst = np.maximum(worst, np.hypot(h, rho - radius))
    return worst.max() / diag


class Problem:
    def __init__(self, X0n, faces, median):
        self.faces, self.nv, self.nf = faces, len(X0n), len(faces)
        self.s = 1.0 / median
        self.edges = unique_edges(faces)
        lens = np.linalg.norm(X0n[self.edges[:, 0]] - X0n[self.edges[:, 1]], axis=1)
        self.act = np.minimum(0.2 * median, lens)
        self.triples = grid_triples(faces, self.nv)
        nv, nf = self.nv, self.nf
        self.ox, self.oc, self.or_, self.on = 0, 3 * nv, 3 * nv + 3 * nf, 3 * nv + 4 * nf
        self.n = 3 * nv + 7 * nf
        self.wc = self.wf = 0.0
        self.anchor = X0n.copy()
        self.use_fair = True

    def split(self, z):
        nv, nf = self.nv, self.nf
        return (z[:3 * nv].reshape(nv, 3), z[self.oc:self.oc + 3 * nf].reshape(nf, 3), z[self.or_:self.or_ + nf],
                z[self.on:].reshape(nf, 3))

    def residuals(self, z):
        X, C, R, N = self.split(z)
        s = self.s
        fi = np.repeat(np.arange(self.nf), 4)
        vi = self.faces.reshape(-1)
        d = X[vi] - C[fi]
        nn = np.linalg.norm(N, axis=1)
        nh = N / nn[:, None]
        r = [s * np.einsum("ij,ij->i", nh[fi], d), s * (np.linalg.norm(d, axis=1) - R[fi]), nn - 1.0,
             (self.wc * s * (X - self.anchor)).reshape(-1)]
        if self.use_fair:
            t = self.triples
            r.append((self.wf * s * (X[t[:, 0]] - 2 * X[t[:, 1]] + X[t[:, 2]])).reshape(-1))
        ln = np.linalg.norm(X[self.edges[:, 0]] - X[self.edges[:, 1]], axis=1)
        tt = np.where(ln < self.act, 1.0 - ln / self.act, 0.0)
        r.append(3.0 * tt * tt)
        return np.concatenate(r)

    def jacobian(self, z):
        X, C, R, N = self.split(z)
        s, nv, nf = self.s, self.nv, self.nf
        fi = np.repeat(np.arange(nf), 4)
        vi = self.faces.reshape(-1)
        m = len(vi)
        d = X[vi] - C[fi]
        ln = np.linalg.norm(d, axis=1)
        u = d / ln[:, None]
        nn = np.linalg.norm(N, axis=1)
        nh = N / nn[:, None]
        rows, cols, vals = [], [], []

        def add(r, c, v):
            rows.append(np.broadcast_to(r, np.shape(v)).reshape(-1))
            cols.append(np.broadcast_to(c, np.shape(v)).reshape(-1))
            vals.append(np.asarray(v).reshape(-1))

        k3 = np.arange(3)
        r0 = np.arange(m)  # plane residuals
        r1 = m + np.arange(m)  # sphere residuals
        add(r0[:, None], 3 * vi[:, None] + k3, s * nh[fi])
        add(r0[:, None], self.oc + 3 * fi[:, None] + k3, -s * nh[fi])
        dn = (d - np.einsum("ij,ij->i", d, nh[fi])[:, None] * nh[fi]) / nn[fi][:, None]
        add(r0[:, None], self.on + 3 * fi[:, None] + k3, s * dn)
        add(r1[:, None], 3 * vi[:, None] + k3, s * u)
        add(r1[:, None], self.oc + 3 * fi[:, None] + k3, -s * u)
        add(r1, self.or_ + fi, np.full(m, -s))
        row = 2 * m
        add(row + np.arange(nf)[:, None], self.on + 3 * np.arange(nf)[:, None] + k3, nh)
        row += nf
        add(row + np.arange(3 * nv), np.arange(3 * nv), np.full(3 * nv, self.wc * s))
        row += 3 * nv
        if self.use_fair:
            t = self.triples
            nt = len(t)
            rr = row + 3 * np.arange(nt)[:, None] + k3
            for j, c in enumerate((1.0, -2.0, 1.0)):
                add(rr, 3 * t[:, j][:, None] + k3, np.full((nt, 3), c * self.wf * s))
            row += 3 * nt
        e = self.edges
        de = X[e[:, 0]] - X[e[:, 1]]
        le = np.linalg.norm(de, axis=1)
        tt = np.where(le < self.act, 1.0 - le / self.act, 0.0)
        g = (-6.0 * tt / self.act / np.maximum(le, 1e-300))[:, None] * de
        re = row + np.arange(len(e))[:, None]
        add(re, 3 * e[:, 0][:, None] + k3, g)
        add(re, 3 * e[:, 1][:, None] + k3, -g)
        row += len(e)
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(row, self.n))


def fit_circles(X, faces):
    P = X[faces]
    m = P.mean(axis=1)
    nrm = sum(np.cross(P[:, i] - m, P[:, (i + 1) % 4] - m) for i in range(4))
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    e1 = P[:, 0] - m
    e1 -= np.einsum("ij,ij->i", e1, nrm)[:, None] * nrm
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(nrm, e1)
    C = np.empty_like(m)
    for f in range(len(faces)):
        x = (P[f] - m[f]) @ e1[f]
        y = (P[f] - m[f]) @ e2[f]
        A = np.stack([2 * x, 2 * y, np.ones(4)], 1)
        sol = np.linalg.lstsq(A, x * x + y * y, rcond=None)[0]
        C[f] = m[f] + sol[0] * e1[f] + sol[1] * e2[f]
    R = np.linalg.norm(P - C[:, None], axis=2).mean(axis=1)
    return C, R, nrm


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("input")
    ap.add_argument("csv")
    ap.add_argument("--budget", type=float, default=120.0, help="wall-time budget in seconds")
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--tolerance", type=float, default=1e-10)
    ap.add_argument("--ftol", type=float, default=1e-8,
                    help="least_squares ftol = xtol = gtol per round (scipy's default)")
    ap.add_argument("--max-nfev", type=int, default=20, help="function evaluations per round at most")
    a = ap.parse_args()

    X, faces = read_obj(a.input)
    diag = np.linalg.norm(X.max(0) - X.min(0))
    t0 = time.perf_counter()
    excluded = 0.0  # time spent measuring, not counted
    history = []
    origin = X.mean(0)
    Xn = (X - origin) / diag
    e = unique_edges(faces)
    median = np.median(np.linalg.norm(Xn[e[:, 0]] - Xn[e[:, 1]], axis=1))
    prob = Problem(Xn, faces, median)
    C, R, Nrm = fit_circles(Xn, faces)
    z = np.concatenate([Xn.reshape(-1), C.reshape(-1), R, Nrm.reshape(-1)])
    best = [np.inf]

    def record(zz):
        nonlocal excluded
        m0 = time.perf_counter()
        Xc = zz[:3 * prob.nv].reshape(-1, 3) * diag + origin
        c = max_circularity(Xc, faces, np.linalg.norm(Xc.max(0) - Xc.min(0)))
        best[0] = min(best[0], c)
        excluded += time.perf_counter() - m0
        history.append((time.perf_counter() - t0 - excluded, c))
        return c

    def jac(zz):
        J = prob.jacobian(zz)
        record(zz)
        return J

    record(z)
    nfev = 0
    for rnd in range(a.rounds):
        # dupin's schedule: round 0 with f_Δ and closeness to the input; then f_Δ dropped,
        # closeness anchored at the round-0 result, weights 1e-2 and ×1e-2 per round.
        mult = 1.0 if rnd == 0 else 0.01 ** rnd
        if rnd == 1:
            prob.use_fair = False
            prob.anchor = z[:3 * prob.nv].reshape(-1, 3).copy()
        prob.wc, prob.wf = 1.0 * mult, 0.3 * mult
        left = a.budget - (time.perf_counter() - t0 - excluded)
        if left <= 0 or best[0] <= a.tolerance:
            break
        res = least_squares(prob.residuals, z, jac=jac, method="trf", tr_solver="lsmr", x_scale=1.0,
                            ftol=a.ftol, xtol=a.ftol, gtol=a.ftol, max_nfev=a.max_nfev)
        z = res.x
        nfev += res.nfev
        if history[-1][1] <= a.tolerance:
            break
    with open(a.csv, "w") as f:
        f.write("seconds,max_circularity\n")
        for t, c in history:
            f.write(f"{t:.6f},{c:.6e}\n")
    bt = min(t for t, c in history if c == best[0])
    print(f"scipy {scipy.__version__} least_squares trf/lsmr: {len(history)} Jacobians, {nfev} evaluations, "
          f"best max circularity {best[0]:.3g} at {bt:.2f} s, total {history[-1][0]:.2f} s")


if __name__ == "__main__":
    sys.exit(main())
