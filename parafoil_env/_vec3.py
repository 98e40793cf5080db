"""3-vector and 3x3 helpers on tuples, compiled by numba (no heap allocation).

Vectors are 3-tuples, matrices 9-tuples in row-major order. Used by the
dynamics kernel; kept apart so that the physics reads as the paper's equations.
"""

from numba import njit

_jit = njit(cache=True, inline="always", error_model="numpy")


@_jit
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@_jit
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@_jit
def scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


@_jit
def hadamard(d, a):
    """diag(d) a."""
    return (d[0] * a[0], d[1] * a[1], d[2] * a[2])


@_jit
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@_jit
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@_jit
def mv(m, v):
    """m v."""
    return (m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
            m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
            m[6] * v[0] + m[7] * v[1] + m[8] * v[2])


@_jit
def mtv(m, v):
    """m^T v."""
    return (m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
            m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
            m[2] * v[0] + m[5] * v[1] + m[8] * v[2])


@_jit
def congruence(t, m):
    """t^T m t (a body-frame matrix m expressed in inertial axes, t inertial-to-body)."""
    c0 = mv(m, (t[0], t[3], t[6]))
    c1 = mv(m, (t[1], t[4], t[7]))
    c2 = mv(m, (t[2], t[5], t[8]))
    r0 = mtv(t, c0)
    r1 = mtv(t, c1)
    r2 = mtv(t, c2)
    return (r0[0], r1[0], r2[0], r0[1], r1[1], r2[1], r0[2], r1[2], r2[2])


@_jit
def solve(m, b):
    """Solve m x = b for a 3x3 m by cofactors."""
    c00 = m[4] * m[8] - m[5] * m[7]
    c01 = m[5] * m[6] - m[3] * m[8]
    c02 = m[3] * m[7] - m[4] * m[6]
    det = m[0] * c00 + m[1] * c01 + m[2] * c02
    c10 = m[2] * m[7] - m[1] * m[8]
    c11 = m[0] * m[8] - m[2] * m[6]
    c12 = m[1] * m[6] - m[0] * m[7]
    c20 = m[1] * m[5] - m[2] * m[4]
    c21 = m[2] * m[3] - m[0] * m[5]
    c22 = m[0] * m[4] - m[1] * m[3]
    inv = 1.0 / det
    return ((c00 * b[0] + c10 * b[1] + c20 * b[2]) * inv,
            (c01 * b[0] + c11 * b[1] + c21 * b[2]) * inv,
            (c02 * b[0] + c12 * b[1] + c22 * b[2]) * inv)


@_jit
def matsub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3], a[4] - b[4],
            a[5] - b[5], a[6] - b[6], a[7] - b[7], a[8] - b[8])
