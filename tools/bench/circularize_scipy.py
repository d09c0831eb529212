#!/usr/bin/python3
"""A lean scipy baseline for dupin's circularization (docs/benchmarks.md, "Circularization").

Written the way a competitor who wants it fast would write it with numpy + scipy only: every
residual and Jacobian is vectorized (no Python loop over faces, vertices or edges), the sparsity
pattern is built once, and there are two solvers:

  --method lm   (default, the faster one): a hand-written Levenberg–Marquardt on the normal
                equations. The per-face circle variables (centre 3, radius 1, axis on the sphere:
                2 tangent coordinates) are eliminated face by face (batched 6×6 inverses, a Schur
                complement), and the reduced 3·|V| system is factorized by SuperLU
                (scipy.sparse.linalg.splu, symmetric mode, MMD ordering of AᵀA).
  --method lsq  scipy.optimize.least_squares, 'trf' with tr_solver='lsmr', x_scale='jac',
                analytic sparse Jacobian (axis free, gauge residual ‖n‖ − 1), one call per round.

Target functional (the same as src/cas/circularize.cpp, in the same normalized units: centroid 0,
bounding-box diagonal 1, residuals in median edges):
  * per vertex v of face f with circle (c, r, n): n·(v − c) and ‖v − c‖ − r;
  * closeness w_c·(v − anchor); fairness w_f·(u − 2v + w) along flow lines (grid rows/columns);
  * edge safeguard 3·(1 − ℓ/a)² below a = min(0.2 median edge, input length);
  * dupin's schedule: round 0 with f_Δ (0.3) and closeness to the input (1); then f_Δ dropped,
    closeness anchored at the round-0 result with weight 0.1, ×0.01 per round. With lm a round
    ends with an accepted, hardly damped step (μ ≤ 1e-3), as in dupin; with lsq with a call.

Input: an OBJ written by dupin_bench_circularize (a grid of n×n vertices, row-major quads).
Output: a CSV of (seconds, max circularity) after every accepted step (time spent measuring
excluded), and a summary line. Stops when every face is within --tolerance, after --iterations
steps, or after --budget seconds.

Usage: circularize_scipy.py INPUT.obj OUT.csv [--method lm|lsq] [--budget S] [--tolerance 1e-10]
"""
import argparse
import resource
import sys
import time

import numpy as np
import scipy
import scipy.sparse as sp
from scipy.optimize import least_squares
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.sparse.csgraph import reverse_cuthill_mckee
from scipy.sparse.linalg import splu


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
    """Consecutive vertex triples (u, v, w) along the flow lines of a quad grid: w is opposite to u
    at v when the edges vu and vw share no face (set-up only, not timed in the solve loop)."""
    nbr = [set() for _ in range(nv)]
    face_of_edge = {}
    for fi, q in enumerate(faces):
        for i in range(4):
            a, b = int(q[i]), int(q[(i + 1) % 4])
            nbr[a].add(b)
            nbr[b].add(a)
            face_of_edge.setdefault((min(a, b), max(a, b)), set()).add(fi)
    triples = []
    for v in range(nv):
        ns = sorted(nbr[v])
        for i, u in enumerate(ns):
            for w in ns[i + 1:]:
                fu = face_of_edge[(min(u, v), max(u, v))]
                fw = face_of_edge[(min(w, v), max(w, v))]
                if not (fu & fw) and (len(ns) == 4 or (len(ns) == 3 and len(fu) == 1 and len(fw) == 1)):
                    triples.append((u, v, w))
    return np.array(sorted(triples), dtype=np.int64).reshape(-1, 3)


def max_circularity(X, faces):
    """Max over faces and vertices of the distance from the circle through the other three, over
    the bounding-box diagonal (GEOMETRY.md "Measures")."""
    diag = np.linalg.norm(X.max(0) - X.min(0))
    P = X[faces]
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


def fit_circles(X, faces):
    """Per face: Newell normal, Kåsa circle fit in the plane through the centroid (vectorized)."""
    P = X[faces]
    m = P.mean(axis=1)
    nrm = sum(np.cross(P[:, i] - m, P[:, (i + 1) % 4] - m) for i in range(4))
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    e1 = P[:, 0] - m
    e1 -= np.einsum("ij,ij->i", e1, nrm)[:, None] * nrm
    e1 /= np.linalg.norm(e1, axis=1)[:, None]
    e2 = np.cross(nrm, e1)
    x = np.einsum("fkj,fj->fk", P - m[:, None], e1)
    y = np.einsum("fkj,fj->fk", P - m[:, None], e2)
    A = np.stack([2 * x, 2 * y, np.ones_like(x)], 2)
    sol = np.linalg.solve(np.einsum("fki,fkj->fij", A, A), np.einsum("fki,fk->fi", A, x * x + y * y))
    C = m + sol[:, :1] * e1 + sol[:, 1:2] * e2
    R = np.linalg.norm(P - C[:, None], axis=2).mean(axis=1)
    return C, R, nrm


def tangent_basis(N):
    a = np.where((np.abs(N[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    b1 = np.cross(a, N)
    b1 /= np.linalg.norm(b1, axis=1)[:, None]
    return np.stack([b1, np.cross(N, b1)], 2)  # nf×3×2


class Problem:
    """Mesh data and the regularization terms shared by both solvers (normalized coordinates)."""

    def __init__(self, X0n, faces, median):
        self.faces, self.nv, self.nf = faces, len(X0n), len(faces)
        self.s = 1.0 / median
        self.edges = unique_edges(faces)
        self.act = np.minimum(0.2 * median, np.linalg.norm(X0n[self.edges[:, 0]] - X0n[self.edges[:, 1]], axis=1))
        self.triples = grid_triples(faces, self.nv)
        nt = len(self.triples)
        # second-difference operator along flow lines (nt × nv)
        self.L = sp.csr_matrix((np.tile([1.0, -2.0, 1.0], nt), (np.repeat(np.arange(nt), 3), self.triples.ravel())),
                               shape=(nt, self.nv))
        self.wc = 1.0
        self.wf = 0.3
        self.anchor = X0n.copy()
        self.use_fair = True

    def vertex_residuals(self, X):
        """closeness, fairness (if used), safeguard — all on vertices only."""
        s = self.s
        r = [(self.wc * s * (X - self.anchor)).ravel()]
        if self.use_fair:
            r.append((self.wf * s * (self.L @ X)).ravel())
        de = X[self.edges[:, 0]] - X[self.edges[:, 1]]
        le = np.linalg.norm(de, axis=1)
        t = np.where(le < self.act, 1.0 - le / self.act, 0.0)
        r.append(3.0 * t * t)
        return np.concatenate(r), de, le, t


# ------------------------------------------------------------------------------------------------
# Levenberg–Marquardt with the circle variables eliminated (Schur complement) and SuperLU.


class SchurPattern:
    """Structure of the reduced 3|V|×3|V| matrix (face blocks ∪ edge blocks ∪ fairness ∪
    diagonal), built once per phase; `assemble` sums the per-entry values with one bincount, and
    `factor_solve` solves with it.

    linear='banded': LAPACK banded Cholesky (scipy.linalg.cholesky_banded) in the vertex order of
    the smaller bandwidth, the mesh's own or reverse Cuthill–McKee (on row-major grids the mesh's
    own: 3·(columns + 2)). linear='superlu': scipy.sparse.linalg.splu (symmetric mode, MMD)."""

    def __init__(self, prob, with_fair, linear):
        n = 3 * prob.nv
        dof = (3 * prob.faces[:, :, None] + np.arange(3)).reshape(prob.nf, 12)
        rows = [np.repeat(dof, 12, axis=1).ravel(), np.arange(n)]
        cols = [np.tile(dof, (1, 12)).ravel(), np.arange(n)]
        e = prob.edges
        edof = (3 * e[:, :, None] + np.arange(3)).reshape(-1, 6)
        rows.append(np.repeat(edof, 6, axis=1).ravel())
        cols.append(np.tile(edof, (1, 6)).ravel())
        if with_fair:
            F = sp.kron(prob.L.T @ prob.L, sp.eye(3)).tocoo()
            rows.append(F.row)
            cols.append(F.col)
            self.fair_data = F.data
        rows, cols = np.concatenate(rows), np.concatenate(cols)
        self.n, self.dof, self.edof, self.with_fair, self.linear = n, dof, edof, with_fair, linear
        if linear == "superlu":
            key = cols.astype(np.int64) * n + rows
            uniq, self.inv = np.unique(key, return_inverse=True)
            self.indices = (uniq % n).astype(np.int32)
            self.indptr = np.searchsorted(uniq // n, np.arange(n + 1)).astype(np.int32)
            self.nnz = len(uniq)
            return
        # banded: vertex order with the smaller bandwidth
        band = lambda iperm: int(np.max(np.abs(iperm[rows] - iperm[cols])))
        ident = np.arange(n)
        A = sp.csr_matrix((np.ones(len(rows)), (rows // 3, cols // 3)), shape=(prob.nv, prob.nv))
        vp = reverse_cuthill_mckee(A, symmetric_mode=True)
        perm = (3 * vp[:, None] + np.arange(3)).ravel()
        iperm = np.empty(n, dtype=np.int64)
        iperm[perm] = ident
        if band(ident) <= band(iperm):
            perm, iperm = ident, ident
        pr, pc = iperm[rows], iperm[cols]
        self.keep = pr <= pc
        self.b = int(np.max(pc - pr))
        self.flat = ((self.b + pr - pc) * n + pc)[self.keep]
        self.perm = perm

    def assemble(self, face_vals, diag_vals, edge_vals, fair_scale):
        parts = [face_vals.ravel(), diag_vals, edge_vals.ravel()]
        if self.with_fair:
            parts.append(self.fair_data * fair_scale)
        vals = np.concatenate(parts)
        if self.linear == "superlu":
            data = np.bincount(self.inv, weights=vals, minlength=self.nnz)
            return sp.csc_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))
        return np.bincount(self.flat, weights=vals[self.keep], minlength=(self.b + 1) * self.n).reshape(self.b + 1,
                                                                                                     self.n)

    def factor_solve(self, S, rhs):
        if self.linear == "superlu":
            return splu(S, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options=dict(SymmetricMode=True)).solve(rhs)
        x = np.empty_like(rhs)
        x[self.perm] = cho_solve_banded((cholesky_banded(S, overwrite_ab=True, check_finite=False), False), rhs[self.perm],
                                      check_finite=False)
        return x


def lm_linearize(prob, X, C, R, N):
    """Residuals, cost, gradient pieces and Gauss–Newton blocks at (X, C, R, N)."""
    s, faces = prob.s, prob.faces
    d = X[faces] - C[:, None]  # nf×4×3
    ln = np.linalg.norm(d, axis=2)
    u = d / ln[:, :, None]
    rp = s * np.einsum("fkj,fj->fk", d, N)
    rq = s * (ln - R[:, None])
    rv, de, le, t = prob.vertex_residuals(X)
    cost = 0.5 * (np.sum(rp * rp) + np.sum(rq * rq) + rv @ rv)
    return dict(d=d, u=u, rp=rp, rq=rq, rv=rv, de=de, le=le, t=t), cost


def lm_cost(prob, X, C, R, N):
    s, faces = prob.s, prob.faces
    d = X[faces] - C[:, None]
    rp = s * np.einsum("fkj,fj->fk", d, N)
    rq = s * (np.linalg.norm(d, axis=2) - R[:, None])
    rv = prob.vertex_residuals(X)[0]
    return 0.5 * (np.sum(rp * rp) + np.sum(rq * rq) + rv @ rv)


def lm_step(prob, pat, lin, X, N, mu):
    """One damped Gauss–Newton step: returns δX, δ(face vars) (nf×6), predicted reduction."""
    s, nf, nv = prob.s, prob.nf, prob.nv
    d, u, rp, rq = lin["d"], lin["u"], lin["rp"], lin["rq"]
    B = tangent_basis(N)
    Nb = np.broadcast_to(N[:, None], d.shape)
    # Jacobian rows per (face, corner): Jv 2×3, Jf 2×6 over (c, r, tangent of n)
    Jv = s * np.stack([Nb, u], 2)  # nf×4×2×3
    Jf = np.zeros((nf, 4, 2, 6))
    Jf[:, :, 0, :3] = -s * Nb
    Jf[:, :, 0, 4:] = s * np.einsum("fkj,fjt->fkt", d, B)
    Jf[:, :, 1, :3] = -s * u
    Jf[:, :, 1, 3] = -s
    r2 = np.stack([rp, rq], 2)  # nf×4×2
    Hff = np.einsum("fkri,fkrj->fij", Jf, Jf)
    Hfv = np.einsum("fkri,fkrj->fikj", Jf, Jv).reshape(nf, 6, 12)
    Hvv_blocks = np.einsum("fkri,fkrj->fkij", Jv, Jv)  # nf×4×3×3
    gf = np.einsum("fkri,fkr->fi", Jf, r2)
    gv_face = np.einsum("fkri,fkr->fki", Jv, r2).reshape(nf, 12)
    # vertex-only terms
    wc2 = (prob.wc * s) ** 2
    rv = lin["rv"]
    gv = np.bincount(pat.dof.ravel(), weights=gv_face.ravel(), minlength=3 * nv)
    gv += prob.wc * s * rv[:3 * nv]
    k = 3 * nv
    if prob.use_fair:
        nt = len(prob.triples)
        gv += (prob.wf * s * (prob.L.T @ rv[k:k + 3 * nt].reshape(nt, 3))).ravel()
        k += 3 * nt
    rs = rv[k:]
    act = lin["t"] > 0
    g = np.zeros_like(lin["de"])
    g[act] = (-6.0 * lin["t"][act] / prob.act[act] / lin["le"][act])[:, None] * lin["de"][act]
    Je = np.concatenate([g, -g], 1)  # ne×6
    gv += np.bincount(pat.edof.ravel(), weights=(Je * rs[:, None]).ravel(), minlength=3 * nv)
    He = np.einsum("ei,ej->eij", Je, Je)
    # diagonal of the undamped vertex block (for Marquardt scaling)
    dvv = np.bincount(pat.dof.ravel(), weights=np.einsum("fkii->fki", Hvv_blocks).ravel(), minlength=3 * nv)
    dvv += wc2 + np.bincount(pat.edof.ravel(), weights=np.einsum("eii->ei", He).ravel(), minlength=3 * nv)
    if prob.use_fair:
        dvv += (prob.wf * s) ** 2 * np.repeat(np.asarray((prob.L.multiply(prob.L)).sum(0)).ravel(), 3)
    dff = np.einsum("fii->fi", Hff)
    # eliminate the face variables
    Hinv = np.linalg.inv(Hff + mu * np.einsum("fi,ij->fij", np.maximum(dff, 1e-12), np.eye(6)))
    W = Hinv @ Hfv  # nf×6×12
    blocks = np.zeros((nf, 12, 12))
    for a in range(4):
        blocks[:, 3 * a:3 * a + 3, 3 * a:3 * a + 3] = Hvv_blocks[:, a]
    blocks -= np.einsum("fik,fil->fkl", Hfv, W)
    Hg = np.einsum("fij,fj->fi", Hinv, gf)
    gs = gv - np.bincount(pat.dof.ravel(), weights=np.einsum("fik,fi->fk", Hfv, Hg).ravel(), minlength=3 * nv)
    dv = np.maximum(dvv, 1e-12)
    S = pat.assemble(blocks, wc2 + mu * dv, He, (prob.wf * s) ** 2)
    dX = -pat.factor_solve(S, gs)
    dF = -(Hg + np.einsum("fij,fj->fi", W, dX[pat.dof]))
    gtd = gv @ dX + np.sum(gf * dF)
    dtDd = dv @ (dX * dX) + np.sum(np.maximum(dff, 1e-12) * dF * dF)
    return dX.reshape(nv, 3), dF, 0.5 * (-gtd + mu * dtDd)


def apply_face_step(C, R, N, dF):
    B = tangent_basis(N)
    Nn = N + np.einsum("fjt,ft->fj", B, dF[:, 4:])
    return C + dF[:, :3], R + dF[:, 3], Nn / np.linalg.norm(Nn, axis=1)[:, None]


def solve_lm(prob, X, C, R, N, record, done, budget_left, max_iter, linear):
    pats = {}
    rnd, mu, nu, it = 0, 1e-4, 2.0, 0
    set_round(prob, 0, X)
    lin, cost = lm_linearize(prob, X, C, R, N)
    while it < max_iter and budget_left() > 0:
        it += 1
        if prob.use_fair not in pats:
            pats[prob.use_fair] = SchurPattern(prob, prob.use_fair, linear)
        dX, dF, pred = lm_step(prob, pats[prob.use_fair], lin, X, N, mu)
        Xt = X + dX
        Ct, Rt, Nt = apply_face_step(C, R, N, dF)
        new = lm_cost(prob, Xt, Ct, Rt, Nt)
        rho = (cost - new) / pred if pred > 0 else -1.0
        if rho > 0:
            X, C, R, N = Xt, Ct, Rt, Nt
            low_damping = mu <= 1e-3
            mu *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            if record(X) and done():
                break
            if low_damping:  # a hardly damped, accepted step ends the round (as in dupin)
                rnd += 1
                set_round(prob, rnd, X)
                if rnd == 1:
                    mu = 1e-10  # proximal phase: the closeness term damps, as dupin's radius 1e10
            lin, cost = lm_linearize(prob, X, C, R, N)
        else:
            mu *= nu
            nu *= 2.0
    return it, X


def set_round(prob, rnd, X):
    """dupin's schedule: round 0 closeness 1 + f_Δ 0.3 to the input; round r ≥ 1 closeness
    0.1·0.01^(r−1) anchored at the round-0 result, no f_Δ. At most 9 weight levels."""
    rnd = min(rnd, 8)
    if rnd == 0:
        prob.wc, prob.wf, prob.use_fair = 1.0, 0.3, True
    else:
        if prob.use_fair:
            prob.anchor = X.copy()
        prob.use_fair = False
        prob.wc, prob.wf = 0.1 * 0.01 ** (rnd - 1), 0.0


# ------------------------------------------------------------------------------------------------
# scipy.optimize.least_squares (trf / lsmr), one call per round.


class LsqJacobian:
    """Fixed sparsity pattern of the full Jacobian; values filled vectorized."""

    def __init__(self, prob, with_fair):
        nv, nf = prob.nv, prob.nf
        self.ox, self.oc, self.orr, self.on = 0, 3 * nv, 3 * nv + 3 * nf, 3 * nv + 4 * nf
        self.n = 3 * nv + 7 * nf
        vi = prob.faces.ravel()
        fi = np.repeat(np.arange(nf), 4)
        m = len(vi)
        k3 = np.arange(3)
        rows, cols = [], []

        def add(r, c):
            r, c = np.broadcast_arrays(r, c)
            rows.append(r.ravel())
            cols.append(c.ravel())

        rp, rq = 2 * np.arange(m), 2 * np.arange(m) + 1
        add(rp[:, None], 3 * vi[:, None] + k3)
        add(rp[:, None], self.oc + 3 * fi[:, None] + k3)
        add(rp[:, None], self.on + 3 * fi[:, None] + k3)
        add(rq[:, None], 3 * vi[:, None] + k3)
        add(rq[:, None], self.oc + 3 * fi[:, None] + k3)
        add(rq, self.orr + fi)
        row = 2 * m
        add(row + np.arange(nf)[:, None], self.on + 3 * np.arange(nf)[:, None] + k3)
        row += nf
        add(row + np.arange(3 * nv), np.arange(3 * nv))
        row += 3 * nv
        if with_fair:
            Lk = sp.kron(prob.L, sp.eye(3)).tocoo()
            add(row + Lk.row, Lk.col)
            self.fair = Lk.data
            row += Lk.shape[0]
        e = prob.edges
        add(row + np.arange(len(e))[:, None], np.concatenate([3 * e[:, :1] + k3, 3 * e[:, 1:] + k3], 1))
        row += len(e)
        self.rows, self.cols, self.m = np.concatenate(rows), np.concatenate(cols), row
        self.with_fair = with_fair
        J = sp.csr_matrix((np.arange(len(self.rows), dtype=float) + 1, (self.rows, self.cols)), shape=(row, self.n))
        self.order = (J.data - 1).astype(np.int64)  # COO entry feeding each CSR slot
        self.indices, self.indptr = J.indices, J.indptr

    def split(self, prob, z):
        nv, nf = prob.nv, prob.nf
        return (z[:3 * nv].reshape(nv, 3), z[self.oc:self.orr].reshape(nf, 3), z[self.orr:self.on],
                z[self.on:].reshape(nf, 3))

    def residuals(self, prob, z):
        X, C, R, N = self.split(prob, z)
        s = prob.s
        d = X[prob.faces] - C[:, None]
        rp = s * np.einsum("fkj,fj->fk", d, N)
        rq = s * (np.linalg.norm(d, axis=2) - R[:, None])
        return np.concatenate([np.stack([rp, rq], 2).ravel(), np.linalg.norm(N, axis=1) - 1.0,
                               prob.vertex_residuals(X)[0]])

    def jacobian(self, prob, z):
        X, C, R, N = self.split(prob, z)
        s, nf = prob.s, prob.nf
        d = (X[prob.faces] - C[:, None]).reshape(-1, 3)
        u = d / np.linalg.norm(d, axis=1)[:, None]
        Nf = np.repeat(N, 4, axis=0)
        m = len(d)
        vals = [s * Nf, -s * Nf, s * d, s * u, -s * u, np.full(m, -s),
                N / np.linalg.norm(N, axis=1)[:, None], np.full(3 * prob.nv, prob.wc * s)]
        if self.with_fair:
            vals.append(self.fair * prob.wf * s)
        _, de, le, t = prob.vertex_residuals(X)
        g = np.where((t > 0)[:, None], (-6.0 * t / prob.act / np.maximum(le, 1e-300))[:, None] * de, 0.0)
        vals.append(np.concatenate([g, -g], 1))
        v = np.concatenate([np.ravel(x) for x in vals])
        return sp.csr_matrix((v[self.order], self.indices, self.indptr), shape=(self.m, self.n))


class Stop(Exception):
    """Ends a least_squares call from inside (scipy has no callback for it in 1.10)."""


def solve_lsq(prob, X, C, R, N, record, done, budget_left, args):
    z = np.concatenate([X.ravel(), C.ravel(), R, N.ravel()])
    jacs = {True: LsqJacobian(prob, True), False: LsqJacobian(prob, False)}
    nfev = 0
    last = [z]
    for rnd in range(args.rounds):
        set_round(prob, rnd, z[:3 * prob.nv].reshape(-1, 3))
        if budget_left() <= 0 or done():
            break
        J = jacs[prob.use_fair]

        def jac(zz):
            last[0] = zz
            if record(zz[:3 * prob.nv].reshape(-1, 3)) or budget_left() <= 0:
                raise Stop(zz)
            return J.jacobian(prob, zz)

        try:
            res = least_squares(lambda zz: J.residuals(prob, zz), z, jac=jac, method="trf", tr_solver="lsmr",
                                x_scale=args.x_scale, ftol=args.ftol, xtol=args.ftol, gtol=args.ftol,
                                max_nfev=args.max_nfev)
        except Stop:  # the tolerance is met or the budget is spent
            break
        z = res.x
        nfev += res.nfev
    return nfev, last[0][:3 * prob.nv].reshape(-1, 3)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("input")
    ap.add_argument("csv")
    ap.add_argument("--clean", help="the exact net (OBJ): print the result's rms distance to it")
    ap.add_argument("--method", choices=["lm", "lsq"], default="lm")
    ap.add_argument("--linear", choices=["banded", "superlu"], default="banded",
                    help="lm: banded Cholesky (LAPACK) or SuperLU for the reduced system")
    ap.add_argument("--budget", type=float, default=150.0, help="wall-time budget in seconds")
    ap.add_argument("--tolerance", type=float, default=1e-10, help="stop when every face is within this")
    ap.add_argument("--iterations", type=int, default=100, help="lm: steps at most")
    ap.add_argument("--rounds", type=int, default=9, help="lsq: least_squares calls (weight levels)")
    ap.add_argument("--max-nfev", type=int, default=20, help="lsq: evaluations per call at most")
    ap.add_argument("--x-scale", default="jac",
                    help="lsq: least_squares x_scale, 'jac' (default; 10× faster here than 1) or a number")
    ap.add_argument("--ftol", type=float, default=1e-8, help="lsq: ftol = xtol = gtol per call")
    a = ap.parse_args()
    if a.x_scale != "jac":
        a.x_scale = float(a.x_scale)

    X, faces = read_obj(a.input)
    t0 = time.perf_counter()
    excluded = [0.0]  # time spent measuring, not counted
    history = []
    diag = np.linalg.norm(X.max(0) - X.min(0))
    origin = X.mean(0)
    Xn = (X - origin) / diag
    e = unique_edges(faces)
    median = np.median(np.linalg.norm(Xn[e[:, 0]] - Xn[e[:, 1]], axis=1))
    prob = Problem(Xn, faces, median)
    C, R, N = fit_circles(Xn, faces)
    hard = 0.5 * prob.act

    def elapsed():
        return time.perf_counter() - t0 - excluded[0]

    def record(Xc):
        m0 = time.perf_counter()
        c = max_circularity(Xc, faces)
        short = np.linalg.norm(Xc[prob.edges[:, 0]] - Xc[prob.edges[:, 1]], axis=1) / hard
        ok = c <= a.tolerance and short.min() >= 1.0
        excluded[0] += time.perf_counter() - m0
        history.append((elapsed(), c, ok))
        return ok

    record(Xn)
    if a.method == "lm":
        count, Xr = solve_lm(prob, Xn, C, R, N, record, lambda: history[-1][2], lambda: a.budget - elapsed(), a.iterations,
                         a.linear)
        what = f"{count} steps"
    else:
        count, Xr = solve_lsq(prob, Xn, C, R, N, record, lambda: history[-1][2], lambda: a.budget - elapsed(), a)
        what = f"{len(history) - 1} Jacobians, {count} evaluations"
    with open(a.csv, "w") as f:
        f.write("seconds,max_circularity\n")
        for t, c, _ in history:
            f.write(f"{t:.6f},{c:.6e}\n")
    best = min(c for _, c, _ in history)
    bt = min(t for t, c, _ in history if c == best)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    label = f"hand-written LM (Schur complement, {a.linear})" if a.method == "lm" else "least_squares trf/lsmr"
    extra = ""
    if a.clean:
        clean = read_obj(a.clean)[0]
        rms = np.sqrt(np.mean(np.sum((Xr * diag + origin - clean) ** 2, axis=1)))
        ce = unique_edges(faces)
        extra = f", rms distance to the clean net {rms / np.median(np.linalg.norm(clean[ce[:, 0]] - clean[ce[:, 1]], axis=1)):.3g} median edges"
    print(f"scipy {scipy.__version__} {label}: {what}, best max circularity {best:.3g} at {bt:.2f} s, "
          f"total {history[-1][0]:.2f} s, peak {peak:.0f} MB{extra}")


if __name__ == "__main__":
    sys.exit(main())
