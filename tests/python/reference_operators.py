"""Independent dense NumPy reference for the sphheat operators on small particle clouds.

Written from /work/shared/METHOD.md (the paper's eqs. 2-16), not from the C++ loops. Every
operator is a weighted least-squares fit, solved here through a batched SVD of the weighted design
matrix (``sqrt(W_ij V_j) * design``) instead of the normal equations (moment-matrix inverses) the
C++ uses, so round-off enters along a different path and agreement is a real check.

Everything is dense: an N-particle cloud costs O(N^2) memory and time, which is fine for the
few-hundred-particle clouds of the tests (N = 729 takes well under a second) and nothing else.

Conventions (row 3i+d of an interleaved 3N x N matrix = component d at particle i):
- ``r[i, j] = x_j - x_i``; neighbours of i: all j != i with |x_j - x_i| < 2h (strict);
- ``w[i, j] = W(|x_j - x_i|, h) V_j`` on neighbours, 0 elsewhere;
- dense vector operators are stored as (3, N, N) arrays ``op[d, i, :]``.
"""

from __future__ import annotations

import numpy as np

INTERIOR, DIRICHLET, TYPE_I, TYPE_II = 0, 1, 2, 3

# Least-squares fits whose weighted design matrix has s_min/s_max below this have a moment matrix
# with reciprocal condition below 1e-8 (it is the square): the stencil is degenerate and a
# comparison of two implementations would only compare their round-off.
_MIN_SINGULAR_RATIO = 1e-4


def cubic_spline(d, h):
    """Eq. 2: W(d, h) = 3/(2 pi h^3) {2/3 - xi^2 + xi^3/2 (xi < 1); (2 - xi)^3/6 (1 <= xi < 2); 0}."""
    xi = np.asarray(d, dtype=float) / h
    inner = 2.0 / 3.0 - xi**2 + 0.5 * xi**3
    outer = np.clip(2.0 - xi, 0.0, None) ** 3 / 6.0
    shape = np.where(xi < 1.0, inner, np.where(xi < 2.0, outer, 0.0))
    return 1.5 / (np.pi * h**3) * shape


class Cloud:
    """Positions, volumes, h and the dense pair quantities every operator needs."""

    def __init__(self, positions, volumes, h):
        self.x = np.array(positions, dtype=float)
        self.v = np.array(volumes, dtype=float)
        self.h = float(h)
        n = self.x.shape[0]
        if self.x.shape != (n, 3) or self.v.shape != (n,):
            raise ValueError("positions must be (N, 3) and volumes (N,)")
        self.n = n
        self.r = self.x[None, :, :] - self.x[:, None, :]  # r[i, j] = x_j - x_i
        dist = np.sqrt(np.einsum("ijk,ijk->ij", self.r, self.r))
        self.neighbour = (dist < 2.0 * self.h) & ~np.eye(n, dtype=bool)
        self.w = np.where(self.neighbour, cubic_spline(dist, self.h) * self.v[None, :], 0.0)


def weighted_fit(design, weight):
    """Coefficients of a batch of weighted linear least-squares fits.

    design (B, N, p): row j is the regressor of sample j; weight (B, N) >= 0 (zero drops a sample).
    Returns C (B, p, N) with  argmin_a sum_j weight_j (y_j - design_j . a)^2 = C @ y  for any data y.
    Solved as the pseudo-inverse of sqrt(weight) * design (SVD), times sqrt(weight).
    """
    sw = np.sqrt(weight)
    a = sw[:, :, None] * design
    u, s, vt = np.linalg.svd(a, full_matrices=False)  # a = u diag(s) vt, u (B, N, p)
    ratio = s[:, -1] / s[:, 0]
    if not np.all(ratio >= _MIN_SINGULAR_RATIO):
        bad = int(np.argmin(ratio))
        raise np.linalg.LinAlgError(f"degenerate least-squares stencil in batch entry {bad} (s_min/s_max = {ratio[bad]:.3g})")
    pinv = np.einsum("bqp,bq,bjq->bpj", vt, 1.0 / s, u)  # vt^T diag(1/s) u^T
    return pinv * sw[:, None, :]


def _difference_operator(coef, rows, n):
    """(3, B, N) rows of  sum_j coef[b, :, j] (f_j - f_i)  for particles i = rows[b]."""
    out = np.transpose(coef, (1, 0, 2)).copy()
    out[:, np.arange(len(rows)), rows] -= coef.sum(axis=2).T
    return out


def plain_gradient(cloud):
    """Eqs. 3-4 at every particle: the weighted least-squares gradient fitted to f_j - f_i ~ g . x_ji.

    Returns D (3, N, N): grad f_i[d] = D[d, i] @ f.
    """
    rows = np.arange(cloud.n)
    coef = weighted_fit(cloud.r, cloud.w)  # (N, 3, N)
    return _difference_operator(coef, rows, cloud.n)


def _axes(normals):
    """k = argmax |n_k| and the other two axes (l, m) in increasing order, per row."""
    k = np.argmax(np.abs(normals), axis=1)
    l = np.where(k == 0, 1, 0)
    m = np.where(k == 2, 1, 2)
    return k, l, m


def type_i_rows_elimination(cloud, rows, normals):
    """Eqs. 10-13 at particles `rows` with unit constraint normals `normals` (B, 3).

    n . grad T = kappa is solved for the component k of largest |n_k|:
    grad_k = A grad_l + B grad_m + C, A = -n_l/n_k, B = -n_m/n_k, C = kappa/n_k, and the free pair
    (grad_l, grad_m) is the weighted fit of T_ji - C x_ji,k against s_ji = (A x_k + x_l, B x_k + x_m).
    Returns (G rows (3, B, N), K coefficients (3, B)) with grad T_i = G_i @ T + K_i kappa_i.
    """
    b_idx = np.arange(len(rows))
    k, l, m = _axes(normals)
    nk = normals[b_idx, k]
    a_c = -normals[b_idx, l] / nk
    b_c = -normals[b_idx, m] / nk
    r = cloud.r[rows]  # (B, N, 3)
    rk, rl, rm = (r[b_idx, :, ax] for ax in (k, l, m))  # each (B, N)
    s = np.stack([a_c[:, None] * rk + rl, b_c[:, None] * rk + rm], axis=2)  # (B, N, 2)
    coef = weighted_fit(s, cloud.w[rows])  # (B, 2, N)
    free_t = _difference_operator(coef, rows, cloud.n)  # (2, B, N): T part of (grad_l, grad_m)
    free_k = -np.einsum("bpj,bj->pb", coef, rk) / nk  # (2, B): kappa part, from -C x_ji,k
    g = np.empty((3, len(rows), cloud.n))
    kap = np.empty((3, len(rows)))
    g[l, b_idx] = free_t[0]
    g[m, b_idx] = free_t[1]
    g[k, b_idx] = a_c[:, None] * free_t[0] + b_c[:, None] * free_t[1]
    kap[l, b_idx] = free_k[0]
    kap[m, b_idx] = free_k[1]
    kap[k, b_idx] = a_c * free_k[0] + b_c * free_k[1] + 1.0 / nk
    return g, kap


def type_i_rows_nullspace(cloud, rows, normals):
    """The same constrained fit as eqs. 10-13, parametrised without choosing axes.

    The minimiser of sum_j w_ij (T_ji - g . x_ji)^2 subject to n . g = kappa is unique, so any
    parametrisation of the plane gives it: g = kappa n + Q y with Q (3 x 2) an orthonormal basis of
    n's complement, y the weighted fit of T_ji - kappa n . x_ji against Q^T x_ji.
    """
    vt = np.linalg.svd(normals[:, None, :])[2]  # (B, 3, 3); rows 1, 2 span n's complement
    q = np.transpose(vt[:, 1:, :], (0, 2, 1))  # (B, 3, 2)
    r = cloud.r[rows]
    coef = weighted_fit(np.einsum("bjd,bdp->bjp", r, q), cloud.w[rows])  # (B, 2, N)
    y_t = _difference_operator(coef, rows, cloud.n)  # (2, B, N)
    y_k = -np.einsum("bpj,bjd,bd->pb", coef, r, normals)  # (2, B)
    g = np.einsum("bdp,pbj->dbj", q, y_t)
    kap = np.einsum("bdp,pb->db", q, y_k) + normals.T
    return g, kap


def interpolation_weights(cloud, rows, use):
    """Eqs. 14-16: c_ij = What_ij V_j for particles `rows`, from neighbours j with use[j] True.

    What_ij V_j is the weight of f_j in the value at x_i of the weighted linear fit
    f_j ~ a + b . x_ji, i.e. the first row of the fit's coefficient matrix (coordinates scaled by
    h, which changes neither the fit nor the weights). Returns (B, N), zero outside the stencil.
    """
    p = np.concatenate([np.ones(cloud.r[rows].shape[:2] + (1,)), cloud.r[rows] / cloud.h], axis=2)
    return weighted_fit(p, cloud.w[rows] * use[None, :])[:, 0, :]


def boundary_gradient(cloud, classes, constraint_normal, type_ii="known", type_i_form="elimination"):
    """(G, K), each (3, N, N): grad T = G T + K kappa with the paper's boundary treatment.

    Interior and Dirichlet particles: plain gradient. Type I: constrained fit (eqs. 10-13), the
    kappa coefficient in column i. Type II: interpolation of the gradients (eqs. 14-16), from the
    non-type-II neighbours ("known"), or from all neighbours with the type II gradients coupled
    ("all": g_II = P g_II + R solved densely).
    """
    classes = np.asarray(classes)
    n = cloud.n
    g = plain_gradient(cloud)
    kmat = np.zeros((3, n, n))
    t1 = np.flatnonzero(classes == TYPE_I)
    t2 = np.flatnonzero(classes == TYPE_II)
    if t1.size:
        rows_fn = {"elimination": type_i_rows_elimination, "nullspace": type_i_rows_nullspace}[type_i_form]
        g1, k1 = rows_fn(cloud, t1, np.asarray(constraint_normal, dtype=float)[t1])
        g[:, t1] = g1
        kmat[:, t1, t1] = k1
    if t2.size:
        known = classes != TYPE_II
        g[:, t2] = 0.0
        if type_ii == "known":
            c = interpolation_weights(cloud, t2, known)  # zero in type II columns
            g[:, t2] = np.einsum("aj,djn->dan", c, g)
            kmat[:, t2] = np.einsum("aj,djn->dan", c, kmat)
        elif type_ii == "all":
            c = interpolation_weights(cloud, t2, np.ones(n, dtype=bool))
            coupled = np.eye(t2.size) - c[:, t2]
            c_known = np.where(known[None, :], c, 0.0)
            for op in (g, kmat):
                rhs = np.einsum("aj,djn->dan", c_known, op)
                op[:, t2] = np.stack([np.linalg.solve(coupled, rhs[d]) for d in range(3)])
        else:
            raise ValueError(f"type_ii must be 'known' or 'all', not {type_ii!r}")
    return g, kmat


def interleave(op):
    """(3, N, M) -> (3N, M) with row 3i+d = op[d, i]."""
    return np.transpose(op, (1, 0, 2)).reshape(3 * op.shape[1], op.shape[2])


def per_axis(conductivity, n):
    """Conductivity as (N, 3): a scalar, (3,) per axis, (N,) per particle or (N, 3)."""
    lam = np.asarray(conductivity, dtype=float)
    if lam.shape == (n,):
        lam = lam[:, None]
    return np.broadcast_to(lam, (n, 3))


class Boundary:
    """Classes, constraint normals and kappa = c0 + c1 T from patch memberships and conditions.

    bcs maps every patch name to ("temperature", value), ("flux", q) or ("convection", alpha, Ta).
    - any temperature patch -> Dirichlet; else exactly one patch -> type I; else -> type II.
    - type I: lambda dT/dn (per axis: n . Lambda grad T) = qbar or alpha (Ta - T); divided by
      |Lambda n| it reads n' . grad T = kappa with n' = Lambda n / |Lambda n|.
    """

    def __init__(self, n, membership, patch_names, bcs, conductivity):
        particle, patch, normal = (np.asarray(a) for a in membership)
        missing = set(patch_names) - set(bcs)
        if missing:
            raise ValueError(f"no boundary condition for patches {sorted(missing)}")
        lam = per_axis(conductivity, n)
        self.classes = np.full(n, INTERIOR, dtype=np.uint8)
        self.constraint_normal = np.zeros((n, 3))
        self.c0 = np.zeros(n)
        self.c1 = np.zeros(n)
        for i in np.unique(particle):
            mine = np.flatnonzero(particle == i)
            kinds = [bcs[patch_names[p]][0] for p in patch[mine]]
            if "temperature" in kinds:
                self.classes[i] = DIRICHLET
            elif len(mine) > 1:
                self.classes[i] = TYPE_II
            else:
                self.classes[i] = TYPE_I
                bc = bcs[patch_names[patch[mine[0]]]]
                a = lam[i] * normal[mine[0]]
                size = np.linalg.norm(a)
                self.constraint_normal[i] = a / size
                if bc[0] == "flux":
                    self.c0[i] = bc[1] / size
                elif bc[0] == "convection":
                    self.c0[i] = bc[1] * bc[2] / size
                    self.c1[i] = -bc[1] / size
                else:
                    raise ValueError(f"unknown boundary condition {bc!r}")

    def kappa(self, temperature):
        return self.c0 + self.c1 * np.asarray(temperature, dtype=float)


def semi_discrete(plain, g, kmat, boundary, conductivity, rho, c, source):
    """(A (N, N), b (N,)) of dT/dt = A T + b (eqs. 5-6 with the boundary gradient).

    q_i = Lambda_i (G T + K kappa)_i with kappa = c0 + c1 T, then
    dT_i/dt = (sum_d D_d q_d + Q_i) / (rho_i c_i) with the plain gradient D; Dirichlet rows are 0.
    """
    n = plain.shape[1]
    lam = per_axis(conductivity, n)
    g_eff = g + kmat * boundary.c1[None, None, :]  # G + K diag(c1)
    g0 = kmat @ boundary.c0  # (3, N)
    a = sum(plain[d] @ (lam[:, d, None] * g_eff[d]) for d in range(3))
    b = sum(plain[d] @ (lam[:, d] * g0[d]) for d in range(3)) + np.broadcast_to(source, (n,))
    scale = np.where(boundary.classes == DIRICHLET, 0.0, 1.0 / (np.broadcast_to(rho, (n,)) * np.broadcast_to(c, (n,))))
    return scale[:, None] * a, scale * b
