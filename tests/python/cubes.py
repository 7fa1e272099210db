"""Small test clouds on the cube [-1, 1]^3 and their face conditions, shared by the scheme tests."""

import numpy as np

import sphheat_core as sh

BOX = dict(lower=(-1, -1, -1), upper=(1, 1, 1))


def set_faces(s: sh.Solver, bc: str) -> sh.Solver:
    """'R': convection alpha = 1, Ta = 0; 'N': flux q = 1; 'insulated': flux 0; 'mixed': every
    kind of face (convection, flux on x+ and y-, temperature on z-)."""
    if bc == "R":
        s.set_convection("all", alpha=1.0, ambient=0.0)
    elif bc == "N":
        s.set_flux("all", q=1.0)
    elif bc == "insulated":
        s.set_flux("all", q=0.0)
    elif bc == "mixed":
        s.set_convection("all", alpha=2.0, ambient=0.5)
        s.set_flux(["x+", "y-"], q=1.5)
        s.set_temperature("z-", value=0.3)
    else:
        raise ValueError(bc)
    return s


def cube(bc: str, scheme: str, dx: float = 0.2, jitter: float = 0.0, seed: int = 7, h_over_dx: float = 1.5,
         **options) -> sh.Solver:
    """The box lattice with its conditions set; with jitter > 0 every coordinate that is not on a
    face moves by a uniform amount in [-jitter dx, jitter dx] (fixed seed), so face particles stay
    on their faces and move within them.

    h_over_dx stays 1.5 here rather than following default_h_over_dx (1.0 for the positive scheme
    on compact supports): the general constructor takes h as given, whatever the scheme, and the
    cube tests (jittered clouds at 0.2-0.45 dx, the paper and damped schemes, spectra, figures
    measured at 1.5) verify fixed figures on the same cloud and h for every scheme. Pass
    h_over_dx=1.0 to test the positive scheme at its default."""
    b = sh.Solver.box(**BOX, dx=dx, h_over_dx=h_over_dx)
    p, patch, normal = b.boundary_membership
    x = b.positions.copy()
    if jitter > 0.0:
        step = np.random.default_rng(seed).uniform(-jitter * dx, jitter * dx, x.shape)
        step[np.abs(np.abs(x) - 1.0) < 1e-12] = 0.0
        x += step
    s = sh.Solver(x, b.volumes, b.h, p, patch, normal, b.patch_names, scheme=scheme, **options)
    return set_faces(s, bc)


def spectrum(s: sh.Solver):
    """Dense eigenvalues of A restricted to the free (non-Dirichlet) particles, and rho(A)."""
    a, _ = s.semi_discrete_operator()
    free = s.particle_class != int(sh.ParticleClass.dirichlet)
    ev = np.linalg.eigvals(a[free][:, free].toarray())
    return ev, np.abs(ev).max()


def cube_stl(path) -> str:
    """Writes the cube [-1, 1]^3 as a 12-triangle ASCII STL, outward, to path; returns the path."""
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    lines = ["solid cube"]
    for a, b, c, d in quads:
        for tri in ((a, b, c), (a, c, d)):
            p = v[list(tri)]
            n = np.cross(p[1] - p[0], p[2] - p[0])
            lines += [f"facet normal {n[0]} {n[1]} {n[2]}", "outer loop"]
            lines += [f"vertex {q[0]} {q[1]} {q[2]}" for q in p] + ["endloop", "endfacet"]
    path.write_text("\n".join(lines + ["endsolid cube"]) + "\n")
    return str(path)
