"""Prototypes of issue 18's boundary-area candidates (docs/developer/boundary-areas.md), on the positive scheme's
compact stencils as the solver builds them (read back through positive_stencils, semi_discrete_operator,
boundary_areas and conserved_volumes); nothing here changes the solver.

(ii) ``python examples/area_candidates.py [PART:K ...] [--sphere DX ...] [--heat-sink DX_MM ...] [--sweeps N]``:
project the stencils toward detailed balance with the particle volumes V, keeping every row's moments, so that
the conserved volumes z -> V. Alternating I-projections (Kullback-Leibler), both keeping w >= 0, beta >= 0:
  (a) column balance: w_ij <- w_ij exp(phi_j - phi_i), phi the minimiser of sum_ij V_i w_ij exp(phi_j - phi_i)
      (matrix balancing of B = diag(V) W: then V^T L = 0 exactly);
  (b) per row: [w_i, beta_i] <- prior * exp(Phi_i^T mu), the maximum-entropy member of the row's moment set
      Phi_i u = m_i, m_i the row's own moments before the projection (first moments with the ghosts, all six
      second moments: the edge closures, which read E = M - Lambda, stay as they are).
  Row entries may grow onto the row's 2h neighbours (prior eps times the row's mean weight).

(iv) the same with ``--scale``: the ghost weights of each patch scaled by s_p, every boundary row's neighbour
weights re-solved for the first moments the new ghosts leave (second moments unchanged), z solved again, s_p
updated (damped) by the patch's tessellated area (surface_patches) over its sum a_k. A row whose projection is
infeasible keeps its weights and ghosts.

PART:K is a corpus part of tests/corpus/manifest.json and its spacing index (0 or 1), read from --corpus.
"""
import argparse
import json
import sys
import time
import warnings

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

import sphheat_core as sh


def features(r, h):
    u = r / h
    return np.stack([u[..., 0], u[..., 1], u[..., 2], 0.5 * u[..., 0] ** 2, 0.5 * u[..., 1] ** 2, 0.5 * u[..., 2] ** 2,
                     u[..., 0] * u[..., 1], u[..., 0] * u[..., 2], u[..., 1] * u[..., 2]], axis=-1)


def null_vector(W):
    """z > 0 with z^T L = 0, L = W - diag(row sums); scaled later."""
    n = W.shape[0]
    L = (W - sp.diags(np.asarray(W.sum(axis=1)).ravel())).tocsc()
    top = abs(L.diagonal()).max()
    K = (L / top).T.tolil()  # K z = 0, pin z_0 = 1
    K[0, :] = 0
    K[0, 0] = 1.0
    rhs = np.zeros(n)
    rhs[0] = 1.0
    z = sla.spsolve(K.tocsc(), rhs)
    return z


def balance(W, V, iters=30):
    """phi minimising f = sum V_i w_ij exp(phi_j - phi_i) by Newton (graph-Laplacian Hessian)."""
    n = W.shape[0]
    B = (sp.diags(V) @ W).tocsr()
    phi = np.zeros(n)
    for it in range(iters):
        E = sp.diags(np.exp(-phi)) @ B @ sp.diags(np.exp(phi))
        col = np.asarray(E.sum(axis=0)).ravel()
        row = np.asarray(E.sum(axis=1)).ravel()
        g = col - row
        rel = np.abs(g).max() / max(row.max(), 1e-300)
        if rel < 1e-13:
            break
        S = (E + E.T).tocsr()
        H = sp.diags(np.asarray(S.sum(axis=1)).ravel()) - S
        H = H.tolil()
        H[0, :] = 0
        H[0, 0] = 1.0
        g2 = g.copy()
        g2[0] = 0.0
        d = -sla.spsolve(H.tocsc(), g2)
        f0 = E.sum()
        t = 1.0
        while t > 1e-6:
            p2 = phi + t * d
            if (sp.diags(np.exp(-p2)) @ B @ sp.diags(np.exp(p2))).sum() < f0:
                break
            t *= 0.5
        phi = phi + t * d
    return phi, rel


def row_projection(prior, phi, target, iters=50, tol=1e-12):
    """Batched maximum-entropy Newton: u = prior exp(phi mu), phi (R, K, 9), target (R, 9)."""
    R = prior.shape[0]
    mu = np.zeros((R, 9))
    for it in range(iters):
        u = prior * np.exp(np.clip(np.einsum("rkc,rc->rk", phi, mu), -700, 700))
        g = np.einsum("rkc,rk->rc", phi, u) - target
        res = np.abs(g).max(axis=1) / np.maximum(np.abs(target).max(axis=1), 1e-300)
        if res.max() < tol:
            break
        H = np.einsum("rkc,rk,rkd->rcd", phi, u, phi)
        H = H + (1e-12 * np.trace(H, axis1=1, axis2=2) + 1e-300)[:, None, None] * np.eye(9)
        d = -np.linalg.solve(H, g[..., None])[..., 0]
        mu = mu + d
    u = prior * np.exp(np.clip(np.einsum("rkc,rc->rk", phi, mu), -700, 700))
    res = np.abs(np.einsum("rkc,rk->rc", phi, u) - target).max(axis=1) / np.maximum(np.abs(target).max(axis=1), 1e-300)
    return u, res


def measure(s, area, V=None, sweeps=20, eps=1e-3, label=""):
    t0 = time.time()
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_flux("all", q=1.0)
    A, b = s.semi_discrete_operator()
    b = np.asarray(b)
    ps = s.positive_stencils()
    W = ps["weights"].tocsr()
    beta = np.asarray(ps["beta"])
    part, patch, normal = (np.asarray(a) for a in s.boundary_membership)
    n = s.n_particles
    X = np.asarray(s.positions)
    V = np.asarray(s.volumes) if V is None else V
    # closure part of the forcing per row (uniform unit flux): b_i - sum_k beta_k
    gsum = np.bincount(part, weights=beta, minlength=n)
    closure = b - gsum
    z0 = null_vector(W)
    z0 *= V.sum() / z0.sum()
    area0 = z0 @ b
    # rows: 2h neighbours + own entries; ghosts
    off, idx = s.neighbours()
    h = s.h
    K = int(np.diff(off).max())
    G = max(1, int(np.bincount(part, minlength=n).max()))
    nbr = np.full((n, K), -1)
    for i in range(n):
        nbr[i, :off[i + 1] - off[i]] = idx[off[i]:off[i + 1]]
    valid = nbr >= 0
    r = np.where(valid[..., None], X[np.maximum(nbr, 0)] - X[:, None, :], 0.0)
    Wd = np.zeros((n, K))
    rows, cols = W.nonzero()
    pos = {}
    for i in range(n):
        for q in range(off[i + 1] - off[i]):
            pos[(i, nbr[i, q])] = q
    for i, j, v in zip(rows, cols, W.data if False else np.asarray(W[rows, cols]).ravel()):
        Wd[i, pos[(i, j)]] = v
    ghost = np.full((n, G), -1)
    cnt = np.zeros(n, int)
    for m in range(len(part)):
        if beta[m] > 0:
            ghost[part[m], cnt[part[m]]] = m
            cnt[part[m]] += 1
    gvalid = ghost >= 0
    # physical-unit features scaled: neighbour w * h^2, ghost beta * h
    phiN = np.where(valid[..., None], features(r, h), 0.0)
    phiG = np.zeros((n, G, 9))
    phiG[..., :3] = np.where(gvalid[..., None], normal[np.maximum(ghost, 0)], 0.0)
    phi = np.concatenate([phiN, phiG], axis=1)
    uN = Wd * h * h
    uG = np.where(gvalid, beta[np.maximum(ghost, 0)] * h, 0.0)
    u = np.concatenate([uN, uG], axis=1)
    target = np.einsum("rkc,rk->rc", phi, u)
    mask = np.concatenate([valid, gvalid], axis=1)
    mean_w = uN.sum(axis=1) / np.maximum((uN > 0).sum(axis=1), 1)
    u = np.where(mask & (u <= 0), eps * mean_w[:, None], u)
    u = np.where(mask, u, 0.0)
    res = np.zeros(n)
    hist = []
    for sweep in range(sweeps):
        Wc = sp.csr_matrix((u[:, :K][valid], (np.repeat(np.arange(n), valid.sum(axis=1)), nbr[valid])), shape=(n, n))
        ph, rel = balance(Wc, V)
        fac = np.exp(ph[np.maximum(nbr, 0)] - ph[:, None])
        u[:, :K] = np.where(valid, u[:, :K] * fac, 0.0)
        u, res = row_projection(u, phi, target)
        Wr = sp.csr_matrix((u[:, :K][valid], (np.repeat(np.arange(n), valid.sum(axis=1)), nbr[valid])), shape=(n, n))
        B = sp.diags(V) @ Wr
        out = np.asarray(B.sum(axis=1)).ravel()
        hist.append(np.abs(np.asarray(B.sum(axis=0)).ravel() - out).max() / out.max())
    Wn = sp.csr_matrix((u[:, :K][valid] / (h * h), (np.repeat(np.arange(n), valid.sum(axis=1)), nbr[valid])), shape=(n, n))
    beta_n = beta.copy()
    for i in range(n):
        for g in range(G):
            if ghost[i, g] >= 0:
                beta_n[ghost[i, g]] = u[i, K + g] / h
    z = null_vector(Wn)
    z *= V.sum() / z.sum()
    bn = np.bincount(part, weights=beta_n, minlength=n) + closure
    area1 = z @ bn
    cost = time.time() - t0
    print(f"{label}: N {n}  sum a/A-1 before {area0 / area - 1:+.4%}  after {area1 / area - 1:+.4%}  "
          f"V.b_new/A-1 {V @ bn / area - 1:+.4%}  max|z/V-1| before {np.abs(z0 / V - 1).max():.3g} after "
          f"{np.abs(z / V - 1).max():.3g}  |V^T L| / max row (last sweeps) {[f'{x:.1e}' for x in hist[-3:]]}  "
          f"row moment residual max {res.max():.1e}  min w {Wn.data.min():.2e}  {cost:.1f} s", flush=True)
    return Wn, beta_n, z


def stl_area(path):
    """Area of a binary or ASCII STL (file units squared)."""
    raw = open(path, "rb").read()
    if raw[:5] == b"solid" and b"facet" in raw[:400]:
        v = np.array([float(x) for ln in raw.decode().splitlines() if ln.strip().startswith("vertex")
                      for x in ln.split()[1:4]]).reshape(-1, 3, 3)
    else:
        m = int(np.frombuffer(raw[80:84], np.uint32)[0])
        rec = np.frombuffer(raw[84:84 + 50 * m], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
        v = rec["v"].astype(float)
    return 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1).sum()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cases", nargs="*", help="corpus part:spacing index")
    ap.add_argument("--sphere", type=float, nargs="*", default=[])
    ap.add_argument("--heat-sink", type=float, nargs="*", default=[])
    ap.add_argument("--sweeps", type=int, default=20)
    ap.add_argument("--scale", action="store_true", help="candidate (iv): per-patch ghost scaling instead of (ii)")
    ap.add_argument("--corpus", default="/tmp/corpus")
    a = ap.parse_args()
    for dx in a.sphere:
        s = sh.Solver.sphere([0, 0, 0], 1.0, dx)
        if a.scale:
            ghost_scaling(s, {nm: 4 * np.pi for nm in s.patch_names}, label=f"sphere dx {dx}")
        else:
            measure(s, 4 * np.pi, sweeps=a.sweeps, label=f"sphere dx {dx}")
    for dx in a.heat_sink:
        path = "examples/heat_sink/heat_sink.stl"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = sh.Solver.from_surface(path, dx * 1e-3, scale=1e-3)
        if a.scale:
            pa = {p["name"]: p["area"] for p in sh.surface_patches(path, scale=1e-3)}
            ghost_scaling(s, pa, label=f"heat sink dx {dx} mm")
        else:
            measure(s, stl_area(path) * 1e-6, sweeps=a.sweeps, label=f"heat sink dx {dx} mm")
    man = json.load(open("tests/corpus/manifest.json"))
    P = {p["name"]: p for p in man["parts"]}
    for c in a.cases:
        name, k = c.split(":")
        p = P[name]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = sh.Solver.from_surface(f"{a.corpus}/{p['primary']}", p["dx"][int(k)], scale=p["scale"])
        if a.scale:
            pa = {q["name"]: q["area"] for q in sh.surface_patches(f"{a.corpus}/{p['primary']}", scale=p["scale"])}
            ghost_scaling(s, pa, label=c)
        else:
            measure(s, p["area"], sweeps=a.sweeps, label=c)


def ghost_scaling(s, patch_areas, outer=8, eps=1e-3, label="", widen=True):
    """Candidate (iv): scale the ghost weights of each patch by s_p and re-solve every boundary row's neighbour
    weights (maximum entropy, the row's own weights as prior, its 2h neighbours at eps times its mean weight)
    for the first moments the new ghosts leave, second moments unchanged; z solved again; s_p updated by
    A_p / a_p until sum a_k over each patch is its area. Quadratic exactness, w >= 0 and beta >= 0 kept."""
    t0 = time.time()
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_flux("all", q=1.0)
    A, b = s.semi_discrete_operator()
    b = np.asarray(b)
    ps = s.positive_stencils()
    W = ps["weights"].tocsr()
    beta0 = np.asarray(ps["beta"])
    part, patch, normal = (np.asarray(a) for a in s.boundary_membership)
    n = s.n_particles
    X = np.asarray(s.positions)
    V = np.asarray(s.volumes)
    a_k0 = np.asarray(s.boundary_areas)
    z0 = np.asarray(s.conserved_volumes)
    closure_k = a_k0 - z0[part] * beta0  # closure part by membership, scaled below by the owner's z (approx.)
    closure_row = b - np.bincount(part, weights=beta0, minlength=n)
    names = list(s.patch_names)
    Ap = np.array([patch_areas[nm] for nm in names])
    total = Ap.sum()
    off, idx = s.neighbours()
    h = s.h
    rows_b = np.unique(part[beta0 > 0])
    K = int(np.diff(off)[rows_b].max())
    G = int(np.bincount(part, minlength=n).max())
    R = len(rows_b)
    nbr = np.full((R, K), -1)
    for q, i in enumerate(rows_b):
        nbr[q, :off[i + 1] - off[i]] = idx[off[i]:off[i + 1]]
    valid = nbr >= 0
    r = np.where(valid[..., None], X[np.maximum(nbr, 0)] - X[rows_b][:, None, :], 0.0)
    Wrow = W[rows_b]
    Wd = np.zeros((R, K))
    for q in range(R):
        lo, hi = Wrow.indptr[q], Wrow.indptr[q + 1]
        col = dict(zip(nbr[q][valid[q]], np.nonzero(valid[q])[0]))
        for j, v in zip(Wrow.indices[lo:hi], Wrow.data[lo:hi]):
            Wd[q, col[j]] = v
    ghost = np.full((R, G), -1)
    where = {int(i): q for q, i in enumerate(rows_b)}
    cnt = np.zeros(R, int)
    for m in range(len(part)):
        if beta0[m] > 0:
            q = where[int(part[m])]
            ghost[q, cnt[q]] = m
            cnt[q] += 1
    gvalid = ghost >= 0
    phiN = np.where(valid[..., None], features(r, h), 0.0)
    uN0 = Wd * h * h
    target = np.einsum("rkc,rk->rc", phiN, uN0)  # neighbour part of the moments
    gn = np.where(gvalid[..., None], normal[np.maximum(ghost, 0)], 0.0)
    gb0 = np.where(gvalid, beta0[np.maximum(ghost, 0)] * h, 0.0)
    target = target + np.concatenate([np.einsum("rg,rgc->rc", gb0, gn), np.zeros((R, 6))], axis=1)  # full first moments
    mean_w = uN0.sum(axis=1) / np.maximum((uN0 > 0).sum(axis=1), 1)
    prior = np.where(valid & (uN0 <= 0), (eps if widen else 0.0) * mean_w[:, None], uN0)
    sp_ = np.ones(len(names))
    hist = []
    for it in range(outer):
        beta = beta0 * sp_[patch]
        gb = np.where(gvalid, beta[np.maximum(ghost, 0)] * h, 0.0)
        tN = target - np.concatenate([np.einsum("rg,rgc->rc", gb, gn), np.zeros((R, 6))], axis=1)
        uN, res = row_projection(prior, phiN, tN)
        bad = ~(res <= 1e-9)  # infeasible or not converged: the row and its ghosts stay as they were
        uN[bad] = uN0[bad]
        res = np.where(bad, 0.0, res)
        for q in np.nonzero(bad)[0]:
            beta[ghost[q][gvalid[q]]] = beta0[ghost[q][gvalid[q]]]
        Wn = W.tolil()
        for q, i in enumerate(rows_b):
            Wn.rows[i] = list(nbr[q][valid[q]][uN[q][valid[q]] > 0])
            Wn.data[i] = list(uN[q][valid[q]][uN[q][valid[q]] > 0] / (h * h))
        Wn = Wn.tocsr()
        z = null_vector(Wn)
        z *= V.sum() / z.sum()
        a_k = z[part] * beta + closure_k * (z[part] / z0[part])
        a_p = np.bincount(patch, weights=a_k, minlength=len(names))
        bn = np.bincount(part, weights=beta, minlength=n) + closure_row
        exact_total = z @ bn
        hist.append((exact_total / total - 1, np.abs(a_p / Ap - 1).max(), res.max()))
        sp_ = sp_ * np.sqrt(Ap / a_p)  # damped: z answers the change
        hist[-1] = hist[-1] + (bad.sum(),)
    cost = time.time() - t0
    print(f"{label}: N {n}, boundary rows {R}; sum a/A-1 before {(z0 @ b) / total - 1:+.4%}; by outer iteration "
          + ", ".join(f"{t:+.4%} (worst patch {p:.2%}, row res {rr:.0e}, rows kept {nb})" for t, p, rr, nb in hist)
          + f"; scales {sp_.min():.4f}..{sp_.max():.4f}; min w {Wn.data.min():.2e}; {cost:.1f} s", flush=True)
    return Wn, beta, z


if __name__ == "__main__":
    main()
