"""The patch-test field of issues 17 and 18, shared by the tests that use it."""
import numpy as np


def harmonic_quadratic(X):
    """T = x^2 + 2y^2 - 3z^2 + xy + yz/2 + x + 2 (harmonic, so the exact steady state of a quadratic-exact scheme)
    and its gradient, in coordinates centred on the cloud X (N, 3) and scaled by its half-extent: (T (N,), grad (N, 3))."""
    c = X.mean(axis=0)
    L = np.ptp(X, axis=0).max() / 2
    x, y, z = ((X - c) / L).T
    T = x * x + 2 * y * y - 3 * z * z + x * y + 0.5 * y * z + x + 2.0
    g = np.c_[2 * x + y + 1, 4 * y + x + 0.5 * z, -6 * z + 0.5 * y] / L
    return T, g
