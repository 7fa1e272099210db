"""A NumPy/SciPy implementation of sphheat's positive scheme for the paper's case R, with fixed or
compact supports: the reference the benchmark measures sphheat against.

It is the method of cpp/src/discretisation/positive_laplacian.cpp, written as well as NumPy/SciPy
allow (every particle's solve batched into array operations, no Python loop over particles):

- neighbours: a SciPy KD-tree (``query_pairs`` below 2h), each row sorted by distance so that a
  trial support is a prefix of it;
- the moment problem: the maximum-entropy weights ``w_k = w0_k exp(phi_k . mu)`` with the
  Brookshaw prior ``w0 = 2 V_j (-W'(r)) / r s^2`` of the cubic spline, features ``r/s`` and the
  second moments over ``s^2``, one ghost per boundary membership (feature ``(n, 0)``, prior 1),
  solved by Newton on the convex dual with the same start, backtracking, Armijo test, round-off
  acceptance and stopping rules as the C++ (``tolerance`` 1e-11, ``accept`` 1e-6, 200 steps): the
  start is the prior scaled to meet the trace of the second moments (``mu = (0, 0, 0, m, m, m, 0,
  0, 0)``, where that lowers the dual and every feature is active), a problem that meets the
  tolerance from it takes one polishing step more (unless below 1e-3 of it), and one that does
  not reach the tolerance from it (and was not found unbounded) is solved again from ``mu = 0``,
  the smaller residual kept (C++ of trial ``3b4f1b9``);
- compact supports: trial radii ``1.2 x (nearest-neighbour distance) x 1.2^k`` below 2h (the
  stencil's h is the radius / 2), then the full 2h; a trial needs at least 6 points (neighbours
  plus ghosts), stops after 12 Newton steps or once the dual falls below -1e4 (infeasible), and is
  taken only when it converged to the tolerance;
- edges and corners: the mixed second moment of each pair of faces is dropped where the wedge is
  convex (no selected neighbour outside either face) and given back through the face conditions,
  ``gamma = 2 n_a^T M n_b`` on the diagonal (``- gamma c1_a c1_b``);
- assembly: the row's weights over ``s^2`` and ``-sum`` on the diagonal, ``beta c1`` from the
  ghosts, weights below 1e-14 of the row's largest dropped; a SciPy CSR matrix.

Case R only: rho = c = lambda = 1 (so the conductivity scale is 1 and its divergence 0), convection
alpha = 1, Ta = 0 on every membership (``c1 = -1``, no right-hand side), normals along the axes
(the box: each dropped mixed moment is one feature). The step is explicit Euler as one CSR product
a step with ``B = I + dt A`` formed once.

``operator(...)`` returns the matrix and a dict of the wall time of each part (``timings``) so the
benchmark can say where the reference spends its time.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

TOLERANCE = 1e-11  # PositiveLaplacianOptions::tolerance
ACCEPT = 1e-6  # PositiveLaplacianOptions::accept (full support only)
MAX_ITERATIONS = 200
FIRST_RADIUS = 1.2
GROWTH = 1.2
TRIAL_ITERATIONS = 12
UNBOUNDED = 1e4  # a trial's dual below -1e4: infeasible
TARGET = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0])  # div(Lambda) s / scale = 0, Lambda / scale = 1
MIXED_FEATURE = {(0, 1): 6, (0, 2): 7, (1, 2): 8}
_D = np.arange(9)


def kernel_derivative(d, h):
    """dW/dr of the cubic spline with support 2h (3-D normalisation 3 / (2 pi h^3))."""
    xi = d / h
    dw = np.where(xi < 1.0, -2.0 * xi + 1.5 * xi**2, -0.5 * (2.0 - xi) ** 2)
    return np.where(xi < 2.0, 3.0 / (2.0 * np.pi * h**3) * dw / h, 0.0)


def features(u):
    """(..., 3) scaled offsets -> (..., 9) features: u, u_a^2 / 2, then u_x u_y, u_x u_z, u_y u_z."""
    return np.concatenate([u, 0.5 * u**2, u[..., [0]] * u[..., [1]], u[..., [0]] * u[..., [2]],
                           u[..., [1]] * u[..., [2]]], axis=-1)


def neighbour_table(x, radius):
    """Padded neighbour table: indices (n, kmax) with -1 for padding, distances (inf for padding)
    and offsets x_j - x_i, each row sorted by distance."""
    n = x.shape[0]
    pairs = cKDTree(x).query_pairs(radius * (1.0 - 1e-12), output_type="ndarray")
    rows = np.concatenate([pairs[:, 0], pairs[:, 1]])
    cols = np.concatenate([pairs[:, 1], pairs[:, 0]])
    off = x[cols] - x[rows]
    dist = np.sqrt(np.einsum("ij,ij->i", off, off))
    # One argsort of row + distance / radius (in [0, 1)): by row, then by distance (20 times faster
    # than lexsort here); equal distances are either both inside a trial radius or both outside.
    order = np.argsort(rows + 0.5 * dist / radius, kind="stable")
    rows, cols, dist = rows[order], cols[order], dist[order]
    count = np.bincount(rows, minlength=n)
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    slot = np.arange(rows.size) - start[rows]
    kmax = int(count.max())
    nbr = np.full((n, kmax), -1)
    nbr[rows, slot] = cols
    d = np.full((n, kmax), np.inf)
    d[rows, slot] = dist
    r = np.zeros((n, kmax, 3))
    r[rows, slot] = x[cols] - x[rows]
    return nbr, d, r, count


def scaled_prior_start(phi, w0, target, active):
    """The C++ start (newton_from in positive_laplacian.cpp), batched: mu = (0, 0, 0, m, m, m, 0, 0, 0)
    with m meeting the trace of the second-moment conditions, sum_k w0_k q_k exp(m q_k) = d_3 + d_4 + d_5
    (q_k = the sum of features 3-5), from log(target / sum w0 q) / q_mean and two scalar Newton steps.
    Only for problems with every feature active. Returns the starts (m, 9) and where they are
    defined (the caller keeps one only where it lowers the dual)."""
    q = phi[..., 3:6].sum(axis=-1)  # (m, k); zero for padding
    trace = target[:, 3:6].sum(axis=1)
    swq = (w0 * q).sum(axis=1)
    swq2 = (w0 * q * q).sum(axis=1)
    ok = active.all(axis=1) & (trace > 0.0) & (swq > 0.0) & (swq2 > 0.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        m = np.where(ok, np.log(np.where(ok, trace, 1.0) / np.where(ok, swq, 1.0)) / np.where(ok, swq2 / swq, 1.0), 0.0)
        going = ok & np.isfinite(m)
        for _ in range(2):
            e = w0 * q * np.exp(np.minimum(m[:, None] * q, 700.0))
            hval, dh = e.sum(axis=1), (e * q).sum(axis=1)
            going &= dh > 0.0  # the C++ loop stops for good where dh <= 0
            m = np.where(going, m - (hval - trace) / np.where(going, dh, 1.0), m)
            going &= np.isfinite(m)
    ok &= np.isfinite(m)
    start = np.zeros((phi.shape[0], 9))
    start[:, 3:6] = np.where(ok, m, 0.0)[:, None]
    return start, ok


def newton(phi, w0, target, active, max_iterations, unbounded=0.0):
    """Newton as the C++ runs it (newton in positive_laplacian.cpp): from the scaled prior
    (scaled_prior_start) where that lowers the dual, and again from mu = 0 for the problems whose
    scaled start neither reached the tolerance nor was found unbounded, keeping the smaller residual.
    Returns w, residual, iterations."""
    w, res, its, dual, guessed = newton_from(phi, w0, target, active, max_iterations, unbounded, guess=True)
    again = guessed & ~(res <= TOLERANCE)
    if unbounded > 0.0:
        again &= ~(dual < -unbounded)
    idx = np.flatnonzero(again)
    if idx.size:
        w2, res2, its2, _, _ = newton_from(phi[idx], w0[idx], target[idx], active[idx], max_iterations, unbounded,
                                           guess=False)
        # As the C++: the zero start wins when it is closer, or when the scaled start ended on a NaN.
        take = (res2 < res[idx]) | (np.isnan(res[idx]) & ~np.isnan(res2))
        t = idx[take]
        w[t], res[t], its[t] = w2[take], res2[take], its2[take]
    return w, res, its


def newton_from(phi, w0, target, active, max_iterations, unbounded=0.0, guess=True):
    """Batched Newton on the duals F(mu) = sum_k w_k(mu) - mu . d of m problems at once.

    phi (m, k, 9) features (zero for padding and for inactive features), w0 (m, k) priors (zero for
    padding), target (m, 9), active (m, 9). Each problem stops, as in the C++, once its residual
    (largest active gradient entry) is <= TOLERANCE, after `max_iterations` steps, when the line
    search cannot move, or (unbounded > 0) once F < -unbounded; its residual is the one computed
    before its last step, as there. The arrays of the problems still running are compressed only
    when some stop (most stop together). With `guess`, each problem starts from its scaled prior
    (scaled_prior_start) where that lowers the dual, else from mu = 0. Returns w, residual,
    iterations, the final dual and whether the scaled start was used."""
    m = phi.shape[0]
    w_out = np.zeros_like(w0)
    f_out = np.zeros(m)
    residual = np.full(m, np.inf)
    iterations = np.zeros(m, np.int64)

    def evaluate(mu_, phi_, w0_, target_):
        w_ = w0_ * np.exp(np.minimum(np.matmul(phi_, mu_[..., None])[..., 0], 700.0))
        return w_, w_.sum(axis=1) - np.einsum("nf,nf->n", mu_, target_)

    ids = np.arange(m)
    ph, pht, w0_, d_, act = phi, phi.transpose(0, 2, 1).copy(), w0, target, active
    mu = np.zeros((m, 9))
    w, f = evaluate(mu, ph, w0_, d_)
    guessed = np.zeros(m, bool)
    if guess:
        start, defined = scaled_prior_start(ph, w0_, d_, act)
        with np.errstate(over="ignore", invalid="ignore"):
            w_s, f_s = evaluate(start, ph, w0_, d_)
        guessed = defined & np.isfinite(f_s) & (f_s < f)
        mu[guessed], w[guessed], f[guessed] = start[guessed], w_s[guessed], f_s[guessed]
    # From the scaled start a problem that meets the tolerance takes one more (polishing) step,
    # unless it is already below 1e-3 of it, as in the C++.
    gs, polished = guessed.copy(), np.zeros(m, bool)
    for it in range(max_iterations + 1):
        g = np.matmul(pht, w[..., None])[..., 0] - d_
        res = np.abs(np.where(act, g, 0.0)).max(axis=1)
        residual[ids], iterations[ids] = res, it
        converged = res <= TOLERANCE
        stop = converged & (~gs | polished | (res <= 1e-3 * TOLERANCE))
        if it >= max_iterations:
            stop[:] = True
        polished |= converged
        if stop.any():
            w_out[ids[stop]], f_out[ids[stop]] = w[stop], f[stop]
            go = ~stop
            ids, ph, pht, w0_, d_, act, mu, w, f, g, res, gs, polished = (
                v[go] for v in (ids, ph, pht, w0_, d_, act, mu, w, f, g, res, gs, polished))
        if ids.size == 0:
            break
        hess = np.matmul(pht * w[:, None, :], ph)
        diag = hess[:, _D, _D]
        top = np.where(act, diag, 0.0).max(axis=1)
        diag[~act] = 1.0
        hess[:, _D, _D] = diag + 1e-14 * top[:, None]
        step = -np.linalg.solve(hess, g[..., None])[..., 0]  # LAPACK, batched
        slope = np.einsum("nf,nf->n", g, step)
        t = np.ones(ids.size)
        moved = np.zeros(ids.size, bool)
        left = np.arange(ids.size)
        for ls in range(40):
            whole = ls == 0  # the first trial (t = 1) of every problem: no gather
            p_l, w0_l, d_l = (ph, w0_, d_) if whole else (ph[left], w0_[left], d_[left])
            m_try = mu[left] + t[left, None] * step[left]
            w_try, f_try = evaluate(m_try, p_l, w0_l, d_l)
            f_l = f[left]
            ok = f_try <= f_l + 1e-4 * t[left] * slope[left]
            near = ~ok & (f_try <= f_l + 1e-13 * np.abs(f_l))
            if near.any():
                ln = left[near]
                g_try = np.matmul(pht[ln], w_try[near][..., None])[..., 0] - d_[ln]
                ok[near] = np.abs(np.where(act[ln], g_try, 0.0)).max(axis=1) < res[ln]
            acc = left[ok]
            mu[acc], w[acc], f[acc] = m_try[ok], w_try[ok], f_try[ok]
            moved[acc] = True
            t[left[~ok]] *= 0.5
            left = left[~ok]
            if left.size == 0:
                break
        stop = ~moved  # stagnated: round-off level of the dual
        if unbounded > 0.0:
            stop |= f < -unbounded
        if stop.any():
            w_out[ids[stop]], f_out[ids[stop]] = w[stop], f[stop]
            go = ~stop
            ids, ph, pht, w0_, d_, act, mu, w, f, gs, polished = (
                v[go] for v in (ids, ph, pht, w0_, d_, act, mu, w, f, gs, polished))
        if ids.size == 0:
            break
    return w_out, residual, iterations, f_out, guessed


class _Stencils:
    """Per-particle results gathered over the support levels."""

    def __init__(self, n, kmax, ng):
        self.values = np.zeros((n, kmax))  # weights / s^2 in the slots of the sorted neighbour table
        self.beta = np.zeros((n, ng))
        self.support = np.zeros(n)  # the stencil's h
        self.active = np.ones((n, 9), bool)
        self.residual = np.full(n, np.inf)
        self.iterations = np.zeros(n, np.int64)


def _solve_level(idx, count, hs, d, r, vol_nbr, gnormal, gvalid, nbr_valid, max_iterations, unbounded=0.0):
    """Sets up and solves the problems of particles idx on supports of `count` nearest neighbours
    (hs: each one's h). Returns the residual, the weights and the active mask (unstored)."""
    k = int(count.max())
    sel = (np.arange(k)[None, :] < count[:, None]) & nbr_valid[idx, :k]
    s = hs[:, None]
    dd = np.where(sel, d[idx, :k], 1.0)
    w0 = np.where(sel, np.maximum(vol_nbr[idx, :k] * 2.0 * -kernel_derivative(dd, s) / dd * s * s, 1e-300), 0.0)
    phi = np.where(sel[..., None], features(r[idx, :k] / s[..., None]), 0.0)
    ng = gnormal.shape[1]
    gphi = np.zeros((idx.size, ng, 9))
    gphi[..., :3] = gnormal[idx]
    phi = np.concatenate([phi, gphi * gvalid[idx][..., None]], axis=1)
    w0 = np.concatenate([w0, gvalid[idx].astype(float)], axis=1)
    # Mixed moments of pairs of ghosts on a convex wedge (no selected neighbour outside either face).
    active = np.ones((idx.size, 9), bool)
    axis = np.argmax(np.abs(gnormal[idx]), axis=2)  # (m, ng)
    rn = np.einsum("mkc,mgc->mkg", r[idx, :k], gnormal[idx])  # r . n_g
    outside = ((rn > 1e-6 * s[..., None]) & sel[..., None]).any(axis=1)  # (m, ng)
    for a in range(ng):
        for b in range(a + 1, ng):
            pair = gvalid[idx, a] & gvalid[idx, b] & ~outside[:, a] & ~outside[:, b]
            dot = np.abs(np.einsum("mc,mc->m", gnormal[idx, a], gnormal[idx, b]))
            pair &= dot <= 0.9
            lo, hi = np.minimum(axis[:, a], axis[:, b]), np.maximum(axis[:, a], axis[:, b])
            for (p, q), feat in MIXED_FEATURE.items():
                active[pair & (lo == p) & (hi == q), feat] = False
    phi = phi * active[:, None, :]
    target = TARGET[None, :] * active
    w, res, its = newton(phi, w0, target, active, max_iterations, unbounded)
    return w, res, its, active, k


def operator(x, vol, h, member_particle, member_normal, support="compact"):
    """The positive scheme's A (dT/dt = A T) for case R on particles x (N, 3) with volumes vol and
    smoothing length h; member_particle/member_normal the boundary memberships (one ghost each).
    Returns (A as CSR, diagonal, info) with info the per-part wall times, supports and counts."""
    if support not in ("compact", "fixed"):
        raise ValueError(f"support must be 'compact' or 'fixed', not {support!r}")
    timings = {}
    t0 = time.perf_counter()
    n = x.shape[0]
    full = 2.0 * h
    nbr, d, r, count = neighbour_table(x, full)
    nbr_valid = nbr >= 0
    vol_nbr = np.where(nbr_valid, vol[np.maximum(nbr, 0)], 0.0)
    nearest = d[:, 0]
    member_particle = np.asarray(member_particle)
    member_normal = np.asarray(member_normal, dtype=float)
    if np.any(np.sort(np.abs(member_normal), axis=1)[:, :2] > 1e-12):
        raise ValueError("reference_scipy.operator: every membership normal must lie along an axis (the box)")
    g_count = np.bincount(member_particle, minlength=n)
    ng = max(int(g_count.max()), 1)
    g_start = np.concatenate([[0], np.cumsum(g_count)[:-1]])
    g_slot = np.arange(member_particle.size) - g_start[member_particle]
    gnormal = np.zeros((n, ng, 3))
    gnormal[member_particle, g_slot] = member_normal
    gvalid = np.zeros((n, ng), bool)
    gvalid[member_particle, g_slot] = True
    timings["neighbours"] = time.perf_counter() - t0

    o = _Stencils(n, nbr.shape[1], ng)
    pending = np.ones(n, bool)
    levels = []  # (radius level, particles solved, particles taken)
    if support == "compact":
        t0 = time.perf_counter()
        radius = FIRST_RADIUS * nearest
        level = 0
        while True:
            cand = np.flatnonzero(pending & (radius < full))
            if cand.size == 0:
                break
            cnt = (d[cand] < radius[cand, None]).sum(axis=1)
            cand, cnt = cand[cnt + g_count[cand] >= 6], cnt[cnt + g_count[cand] >= 6]
            if cand.size:
                w, res, its, active, k = _solve_level(cand, cnt, radius[cand] / 2.0, d, r, vol_nbr, gnormal, gvalid,
                                                      nbr_valid, TRIAL_ITERATIONS, UNBOUNDED)
                ok = np.isfinite(res) & np.all(np.isfinite(w), axis=1) & (res <= TOLERANCE)
                take = cand[ok]
                s = radius[take] / 2.0
                o.values[take, :k] = w[ok, :k] / (s * s)[:, None]
                o.beta[take] = w[ok, k:] / s[:, None]
                o.support[take], o.active[take] = s, active[ok]
                o.residual[take], o.iterations[take] = res[ok], its[ok]
                pending[take] = False
                levels.append((level, int(cand.size), int(take.size)))
            radius = radius * GROWTH
            level += 1
        timings["trial supports"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    rest = np.flatnonzero(pending)
    if rest.size:
        w, res, its, active, k = _solve_level(rest, count[rest], np.full(rest.size, h), d, r, vol_nbr, gnormal, gvalid,
                                              nbr_valid, MAX_ITERATIONS)
        ok = np.isfinite(res) & np.all(np.isfinite(w), axis=1) & (res <= ACCEPT)
        if not ok.all():
            i = rest[np.flatnonzero(~ok)[0]]
            raise ValueError(f"particle {i} at {x[i].tolist()} has no non-negative Laplacian stencil: residual "
                             f"{res[~ok][0]:.3g} on {count[i]} neighbours within 2h")
        o.values[rest, :k] = w[:, :k] / h**2
        o.beta[rest] = w[:, k:] / h
        o.support[rest], o.active[rest] = h, active
        o.residual[rest], o.iterations[rest] = res, its
        levels.append(("2h", int(rest.size), int(rest.size)))
    timings["full supports"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    vals = o.values
    keep = nbr_valid & (vals > 1e-14 * vals.max(axis=1, keepdims=True))
    c1 = -1.0  # convection alpha = 1 on abs(Lambda n) = 1, Ta = 0: kappa = -T
    extra = c1 * o.beta.sum(axis=1)
    # Edge and corner rows: gamma = 2 n_a^T M n_b = 2 sa sb M_pq for each dropped mixed feature.
    m_pq = 0.5 * np.einsum("nk,nka,nkb->nab", vals, r, r)
    sign = np.sign(gnormal.sum(axis=2))  # (n, ng): the sign of each ghost's axis normal
    axis = np.argmax(np.abs(gnormal), axis=2)
    for a in range(ng):
        for b in range(a + 1, ng):
            lo, hi = np.minimum(axis[:, a], axis[:, b]), np.maximum(axis[:, a], axis[:, b])
            for (p, q), feat in MIXED_FEATURE.items():
                rows = np.flatnonzero(gvalid[:, a] & gvalid[:, b] & (lo == p) & (hi == q) & ~o.active[:, feat])
                gamma = 2.0 * sign[rows, a] * sign[rows, b] * m_pq[rows, p, q]
                extra[rows] -= np.where(gamma > 0.0, gamma, 0.0) * c1 * c1
    off_rows = np.broadcast_to(np.arange(n)[:, None], keep.shape)[keep]
    off = sp.csr_matrix((vals[keep], (off_rows, nbr[keep])), shape=(n, n))
    diag = -np.asarray(off.sum(axis=1)).ravel() + extra
    a_mat = sp.csr_matrix(off + sp.diags(diag))
    a_mat.sort_indices()
    timings["assembly"] = time.perf_counter() - t0
    info = dict(timings=timings, support=o.support, levels=levels, residual=o.residual, iterations=o.iterations,
                nnz=int(a_mat.nnz))
    return a_mat, diag, info


def run(a_mat, t0, dt, n_steps):
    """Explicit Euler: n_steps products with B = I + dt A (formed once)."""
    b = sp.csr_matrix(sp.identity(a_mat.shape[0], format="csr") + dt * a_mat)
    t = np.array(t0, dtype=float)
    for _ in range(n_steps):
        t = b @ t
    return t


def compare(dx=0.05, jitter=False, support="compact"):
    """Builds case R on the lattice (or the jittered cube of benchmark.py) with sphheat (1 thread)
    and with this reference; prints and returns where they differ: supports, operator, final field
    at sphheat's gershgorin_dt."""
    import benchmark

    import sphheat_core as sh
    box = dict(lower=(-1.0, -1.0, -1.0), upper=(1.0, 1.0, 1.0))
    s = (benchmark.jittered_solver(sh, dx, 1.0, 1, support) if jitter
         else sh.Solver.box(**box, dx=dx, h_over_dx=1.0, threads=1, support=support))
    s.set_material(rho=1.0, c=1.0, conductivity=1.0)
    s.set_convection("all", alpha=1.0, ambient=0.0)
    mp, _, mn = s.boundary_membership
    a_ref, _, info = operator(s.positions, s.volumes, s.h, mp, mn, support=support)
    a, _ = s.semi_discrete_operator()
    stencils = s.positive_stencils()
    differ = np.flatnonzero(np.abs(stencils["support"] - info["support"]) > 1e-12 * dx)
    n_steps = int(np.ceil(0.2 / s.gershgorin_dt() - 1e-9))
    dt = 0.2 / n_steps
    s.temperature = np.ones(s.n_particles)
    s.advance(0.2, dt)
    field = run(a_ref, np.ones(s.n_particles), dt, n_steps)
    out = dict(n=s.n_particles, levels=info["levels"], timings=info["timings"], support_differs=differ.tolist(),
               operator_difference=float(abs(a - a_ref).max()), largest_entry=float(abs(a).max()),
               field_difference=float(np.abs(field - s.temperature).max()))
    print(f"{'jittered cube' if jitter else 'lattice'}, dx = {dx}, {s.n_particles:,} particles, {support} supports: "
          f"largest operator difference {out['operator_difference']:.3g} (entries up to {out['largest_entry']:.4g}), "
          f"field difference {out['field_difference']:.3g} K at t = 0.2 after {n_steps} steps")
    print("levels (radius level, solved, taken):", info["levels"])
    print("set-up parts (s):", {k: round(v, 3) for k, v in info["timings"].items()})
    for i in differ:
        print(f"  particle {i}: h_i/dx sphheat {stencils['support'][i] / dx:.4f} ({stencils['iterations'][i]} Newton steps, "
              f"residual {stencils['residual'][i]:.2g}), reference {info['support'][i] / dx:.4f} "
              f"({info['iterations'][i]} steps, residual {info['residual'][i]:.2g})")
    return out


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser(description="compare this reference with sphheat on case R")
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--jitter", action="store_true", help="the jittered cube of benchmark.py")
    ap.add_argument("--support", default="compact", choices=["compact", "fixed"])
    args = ap.parse_args()
    compare(args.dx, args.jitter, args.support)
