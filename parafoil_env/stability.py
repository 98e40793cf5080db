"""Linear stability of equilibria of Eq. 20, with the model's neutral directions removed.

chi (Eq. 20) is the state without the joint position. Its Jacobian at a steady
glide has structural zero eigenvalues that say nothing about stability:
- heading: rotating both bodies' yaw and the velocity (uc, vc) about the
  vertical maps a glide to a glide;
- payload yaw: the payload's loads do not depend on its orientation about its
  line (Sec. II), so turning it about its own z axis maps equilibria to equilibria;
- payload spin: with Ib_xx = Ib_yy no moment acts about the line, so rb is a
  first integral (drb/dt = 0 identically).
The first two give right null vectors g (symmetry generators), the third a left
null vector h = e_rb. The spectrum without those zeros is that of the map
J induces on ker(h^T) / span(g): `reduced_jacobian` returns it in an
orthonormal basis of ker(h^T) intersected with span(g)^perp.
"""

from __future__ import annotations

import numpy as np

from parafoil_env.dynamics import euler_rates

CHI = slice(3, 18)   # Eq. 20's chi inside the 18-state


def jacobian(model, state, controls, wind=None, rel_step=1e-6):
    """Central-difference Jacobian d(chi_dot)/d(chi), 15 x 15, in one batched call."""
    x0 = np.asarray(state, dtype=float)
    h = rel_step * np.maximum(1.0, np.abs(x0[CHI]))
    n = h.size
    pert = np.repeat(x0[None, :], 2 * n, axis=0)
    idx = np.arange(n)
    pert[idx, 3 + idx] += h
    pert[n + idx, 3 + idx] -= h
    f, _ = model.derivatives(pert, np.broadcast_to(np.asarray(controls, float), (2 * n, 2)),
                             None if wind is None else np.broadcast_to(wind, (2 * n, 3)))
    return ((f[:n, CHI] - f[n:, CHI]) / (2.0 * h[:, None])).T


def symmetry_generators(state):
    """Heading and payload-yaw generators in chi coordinates (15, 2)."""
    x = np.asarray(state, dtype=float)
    g = np.zeros((15, 2))
    # heading: psi_b, psi_p += eps and (uc, vc) rotated by eps about the vertical
    g[2, 0] = g[5, 0] = 1.0
    g[12, 0], g[13, 0] = -x[16], x[15]
    # payload yaw about its own z axis: Euler rates of a unit body z rate; the
    # payload's body rates are re-expressed in the turned frame
    g[0:3, 1] = euler_rates((np.sin(x[3]), np.cos(x[3]), np.sin(x[4]), np.cos(x[4])), 0.0, 0.0, 1.0)
    g[6, 1], g[7, 1] = x[10], -x[9]
    return g


def first_integrals(params):
    """Left null vectors of the Jacobian (15, k): e_rb when Ib_xx == Ib_yy."""
    ib = params.payload_inertia
    if abs(ib[0] - ib[1]) <= 1e-12 * max(ib):
        h = np.zeros((15, 1))
        h[8, 0] = 1.0
        return h
    return np.zeros((15, 0))


def reduced_basis(state, params):
    """Orthonormal basis (15, m) of ker(h^T) intersected with span(g)^perp."""
    constraints = np.hstack([symmetry_generators(state), first_integrals(params)])
    q, _ = np.linalg.qr(constraints, mode="complete")
    return q[:, constraints.shape[1]:]


def reduced_jacobian(model, state, controls, wind=None, jac=None):
    """The Jacobian on the quotient by the neutral directions (see module doc)."""
    j = jacobian(model, state, controls, wind) if jac is None else jac
    q = reduced_basis(state, model.params)
    return q.T @ j @ q


def reduced_eigenvalues(model, state, controls, wind=None):
    """Eigenvalues of `reduced_jacobian`, sorted by decreasing real part."""
    ev = np.linalg.eigvals(reduced_jacobian(model, state, controls, wind))
    return ev[np.argsort(-ev.real)]


def reduced_eigenvalues_turn(model, state, controls, omega, wind=None):
    """Spectrum of a steady turn at heading rate `omega`: the Jacobian of the
    co-rotating field f - omega g (g the heading generator), reduced as above."""
    dg = np.zeros((15, 15))
    dg[12, 13], dg[13, 12] = -1.0, 1.0        # d/dchi of g's velocity part (-vc, uc)
    j = jacobian(model, state, controls, wind) - omega * dg
    ev = np.linalg.eigvals(reduced_jacobian(model, state, controls, wind, jac=j))
    return ev[np.argsort(-ev.real)]
