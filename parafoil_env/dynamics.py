"""The 9-DOF equations of motion of AIAA 2006-6130, compiled by numba.

This module is the single source of truth for the physics. Everything else
(the `ParafoilModel` API, the RK4 integrator, trims, NDI's A, B0, B_da) calls
these kernels. Parameters arrive packed in a flat float64 array (`pack`), the
longitudinal tables as PCHIP coefficients (`tables.py`).

State (18): xc yc zc, phi_b theta_b psi_b, phi_p theta_p psi_p, pb qb rb,
pp qp rp, uc vc wc (NED, SI, radians). Controls: delta_s in [0, 1], delta_a in
[-0.24, 0.24]. Wind: inertial (NED) air velocity; the aerodynamic and
apparent-mass terms see velocities relative to the air.
"""

import math

import numpy as np
from numba import njit, prange

from parafoil_env import _vec3 as v3
from parafoil_env.tables import lookup

# -- packed parameter layout ---------------------------------------------------
(RHO, G, SPAN, CHORD, SP, SB, XPA, MB, MP, RB, RCPX, RCPZ, CDB, CDL,
 CYB, CYR, CLB, CLP, CLR, CNB, CNP, CNR,
 CL_DA, CD_DA, CY_DA, CM_DA, CLL_DA, CN_DA, CMQ, AERO, MUNK) = range(31)
IB = 31        # payload inertia diag (3)
MF = 34        # apparent + included air mass diag (3)
MPF = 37       # mp + MF diag (3)
JP = 40        # canopy rigid + apparent + included inertia diag (3)
LB = 43        # -I/mb + [Rcb x] Ib^-1 [Rcb x]      (9), see solve_eq4
LP = 52        # (mp I + MF)^-1 - [Rcp x] Jp^-1 [Rcp x]   (9)
LIFT_SCALE, DRAG_SCALE = 61, 62   # multipliers of the tables' CL and CD (domain randomisation)
N_PACKED = 63

RAD2DEG = 180.0 / math.pi


def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def pack(p):
    """Flatten a `ParafoilParams` into the kernel's parameter array."""
    out = np.zeros(N_PACKED)
    mu = p.rigging_rad
    rcb = np.array([0.0, 0.0, p.payload_offset])                       # Sec. II-B
    rcp = np.array([p.line_length * math.sin(mu), 0.0, p.line_length * math.cos(mu)])  # Eq. 16
    mf = np.asarray(p.apparent_mass) + p.included_air_mass             # Eq. 10 + included air
    ib = np.asarray(p.payload_inertia, dtype=float)
    jp = np.asarray(p.canopy_inertia) + np.asarray(p.apparent_inertia) + np.asarray(p.included_air_inertia)
    out[[RHO, G, SPAN, CHORD, SP, SB, XPA, MB, MP]] = (
        p.rho, p.g, p.span, p.chord, p.canopy_area, p.payload_area, p.cg_to_ac,
        p.payload_mass, p.canopy_mass)
    out[[RB, RCPX, RCPZ, CDB, CDL]] = (rcb[2], rcp[0], rcp[2], p.payload_drag_coefficient,
                                       p.line_drag_coefficient)
    out[CYB:CMQ + 1] = (p.CY_beta, p.CY_r, p.Cl_beta, p.Cl_p, p.Cl_r, p.Cn_beta, p.Cn_p, p.Cn_r,
                        p.CL_da, p.CD_da, p.CY_da, p.Cm_da, p.Cl_da, p.Cn_da, p.Cm_q)
    out[LIFT_SCALE], out[DRAG_SCALE] = p.lift_scale, p.drag_scale
    out[AERO] = 1.0 if p.aerodynamics else 0.0
    out[MUNK] = 1.0 if p.munk_moment else 0.0
    out[IB:IB + 3] = ib
    out[MF:MF + 3] = mf
    out[MPF:MPF + 3] = p.canopy_mass + mf
    out[JP:JP + 3] = jp
    sb, sp = _skew(rcb), _skew(rcp)
    out[LB:LB + 9] = (-np.eye(3) / p.payload_mass + sb @ np.diag(1.0 / ib) @ sb).ravel()
    out[LP:LP + 9] = (np.diag(1.0 / (p.canopy_mass + mf)) - sp @ np.diag(1.0 / jp) @ sp).ravel()
    return out


_jit = njit(cache=True, error_model="numpy")
_inline = njit(cache=True, error_model="numpy", inline="always")


@_inline
def attitude(phi, theta, psi):
    """Inertial-to-body direction cosines of 3-2-1 Euler angles (Eqs. 11-12), and
    (sin phi, cos phi, sin theta, cos theta) for the Euler rates."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return ((ct * cp, ct * sp, -st,
             sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct,
             cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct), (sf, cf, st, ct))


@_inline
def euler_rates(trig, p, q, r):
    """Euler-angle rates from body rates (Eqs. 2-3); trig from `attitude`."""
    sf, cf, st, ct = trig
    qr = q * sf + r * cf
    return (p + qr * st / ct, q * cf - r * sf, qr / ct)


@_inline
def body_velocities(x, w, P):
    """Direction cosines and air-relative velocities of the bodies (Eqs. 11-14).

    Returns Tb, Tp, vcb (= Tb Va), vcp (= Tp Va), vb, vp with Va = Vc - wind,
    and both bodies' attitude trigonometry;
    vb = Tb Va + Omega_b x Rcb (Eq. 13), vp = Tp Va + Omega_p x Rcp (Eq. 14,
    with Omega_p where the paper prints Omega_b).
    """
    tb, trig_b = attitude(x[3], x[4], x[5])
    tp, trig_p = attitude(x[6], x[7], x[8])
    va = (x[15] - w[0], x[16] - w[1], x[17] - w[2])
    vcb = v3.mv(tb, va)
    vcp = v3.mv(tp, va)
    vb = v3.add(vcb, v3.cross((x[9], x[10], x[11]), (0.0, 0.0, P[RB])))
    vp = v3.add(vcp, v3.cross((x[12], x[13], x[14]), (P[RCPX], 0.0, P[RCPZ])))
    return tb, tp, vcb, vcp, vb, vp, (trig_b, trig_p)


@_inline
def canopy_loads(vp, coeffs, P):
    """Canopy aerodynamic force and moment at its CG (Eq. 8) for coefficients
    (CL, CD, CY, Cl, Cm, Cn): CX, CZ from lift and drag (Eq. 17), and the
    pitching moment of the force acting at the aerodynamic centre, xpa ahead of
    the CG: M_y = qbar Sp (c Cm - xpa CZ) (the paper prints +xpa CZ)."""
    vel = math.sqrt(v3.dot(vp, vp))
    if vel < 1e-12:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    cl, cd, cy, cll, cm, cn = coeffs
    qs = 0.5 * P[RHO] * vel * vel * P[SP]
    cx = (-cd * vp[0] + cl * vp[2]) / vel
    cz = (-cd * vp[2] - cl * vp[0]) / vel
    return ((qs * cx, qs * cy, qs * cz),
            (qs * P[SPAN] * cll, qs * (P[CHORD] * cm - P[XPA] * cz), qs * P[SPAN] * cn))


@_inline
def air_angles(vp):
    """Airspeed, angle of attack and sideslip (rad) of a body-frame air velocity (Eqs. 18-19)."""
    vel = math.sqrt(v3.dot(vp, vp))
    beta = math.asin(min(1.0, max(-1.0, vp[1] / vel))) if vel > 0.0 else 0.0
    return vel, math.atan2(vp[2], vp[0]), beta


@_inline
def canopy_coefficients(x, vp, ds, da, P, knots, coef, levels):
    """Eq. 17: tables in (alpha_p, delta_s), Table 2 derivatives; |delta_a| in the
    longitudinal terms so that left and right turns mirror (docs/MODEL.md)."""
    vel, alpha, beta = air_angles(vp)
    if vel < 1e-12:
        return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    beta_deg = beta * RAD2DEG
    cl0, cd0, cm0 = lookup(alpha, ds, knots, coef, levels)
    half_v = 0.5 / vel
    ph = x[12] * P[SPAN] * half_v
    qh = x[13] * P[CHORD] * half_v
    rh = x[14] * P[SPAN] * half_v
    ada = abs(da)
    return (P[LIFT_SCALE] * cl0 + P[CL_DA] * ada,
            P[DRAG_SCALE] * cd0 + P[CD_DA] * ada,
            P[CYB] * beta_deg + P[CYR] * rh + P[CY_DA] * da,
            P[CLB] * beta_deg + P[CLP] * ph + P[CLR] * rh + P[CLL_DA] * da,
            cm0 + P[CMQ] * qh + P[CM_DA] * ada,
            P[CNB] * beta_deg + P[CNP] * ph + P[CNR] * rh + P[CN_DA] * da)


@_inline
def delta_a_loads(x, w, side, P):
    """The delta_a column of Eq. 21 (B_da's canopy rows): loads per unit delta_a
    for delta_a of sign `side` (the longitudinal terms use |delta_a|)."""
    vp = body_velocities(x, w, P)[5]
    coeffs = (P[CL_DA] * side, P[CD_DA] * side, P[CY_DA], P[CLL_DA], P[CM_DA] * side, P[CN_DA])
    return canopy_loads(vp, coeffs, P)


@_inline
def aerodynamic_loads(x, vb, vcp, vp, ds, da, P, knots, coef, levels):
    """Payload drag (payload frame), canopy force and moment at its CG (canopy
    frame, line drag included); zero with aerodynamics off."""
    if P[AERO] == 0.0:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    # Eq. 7 with the drag opposing the motion (the paper drops the minus)
    fab = v3.scale(-0.5 * P[RHO] * math.sqrt(v3.dot(vb, vb)) * P[SB] * P[CDB], vb)
    fap, map_ = canopy_loads(vp, canopy_coefficients(x, vp, ds, da, P, knots, coef, levels), P)
    # line drag at mid-line (Sec. III-B), arm -Rcp/2 from the canopy CG
    half_rcp = (0.5 * P[RCPX], 0.0, 0.5 * P[RCPZ])
    vl = v3.add(vcp, v3.cross((x[12], x[13], x[14]), half_rcp))
    fl = v3.scale(-0.5 * P[RHO] * math.sqrt(v3.dot(vl, vl)) * P[SP] * P[CDL], vl)
    return fab, v3.add(fap, fl), v3.add(map_, v3.cross(v3.scale(-1.0, half_rcp), fl))


@_inline
def eq4_rhs(x, ds, da, w, P, knots, coef, levels):
    """Direction cosines, the right-hand side B1..B4 of Eq. 4 and the attitude
    trigonometry."""
    tb, tp, vcb, vcp, vb, vp, trig = body_velocities(x, w, P)
    ob = (x[9], x[10], x[11])
    op = (x[12], x[13], x[14])
    rcb = (0.0, 0.0, P[RB])
    rcp = (P[RCPX], 0.0, P[RCPZ])
    mf = (P[MF], P[MF + 1], P[MF + 2])
    g = P[G]
    fab, fap, map_ = aerodynamic_loads(x, vb, vcp, vp, ds, da, P, knots, coef, levels)
    fgb = v3.scale(P[MB] * g, (tb[2], tb[5], tb[8]))                 # Eq. 7
    fgp = v3.scale(P[MP] * g, (tp[2], tp[5], tp[8]))                 # Eq. 9
    # B1..B4 of Eq. 4 (B4 with IF where the paper prints IM)
    b1 = v3.sub(v3.add(fab, fgb), v3.cross(ob, v3.scale(P[MB], v3.cross(ob, rcb))))
    b2 = v3.add(fap, fgp)
    b2 = v3.sub(b2, v3.cross(op, v3.hadamard((P[MPF], P[MPF + 1], P[MPF + 2]), v3.cross(op, rcp))))
    b2 = v3.add(b2, v3.sub(v3.hadamard(mf, v3.cross(op, vcp)), v3.cross(op, v3.hadamard(mf, vcp))))
    b3 = v3.scale(-1.0, v3.cross(ob, v3.hadamard((P[IB], P[IB + 1], P[IB + 2]), ob)))
    b4 = v3.sub(map_, v3.cross(op, v3.hadamard((P[JP], P[JP + 1], P[JP + 2]), op)))
    if P[MUNK] != 0.0:
        b4 = v3.sub(b4, v3.cross(vp, v3.hadamard(mf, vp)))           # Munk moment
    return tb, tp, b1, b2, b3, b4, trig


@_inline
def solve_eq4(tb, tp, b1, b2, b3, b4, P):
    """Solve Eq. 4 through its structure instead of a 12 x 12 solve.

    The moment rows give dOmega_b = Ib^-1 (B3 + Rcb x Tb Fc) and
    dOmega_p = Jp^-1 (B4 - Rcp x Tp Fc); the force rows then give dVc twice,
    dVc = a_b + Tb^T Lb Tb Fc = a_p + Tp^T Lp Tp Fc, a 3 x 3 system for Fc.
    """
    rcb = (0.0, 0.0, P[RB])
    rcp = (P[RCPX], 0.0, P[RCPZ])
    ib = (P[IB], P[IB + 1], P[IB + 2])
    jp = (P[JP], P[JP + 1], P[JP + 2])
    inv_ib = (1.0 / ib[0], 1.0 / ib[1], 1.0 / ib[2])
    inv_jp = (1.0 / jp[0], 1.0 / jp[1], 1.0 / jp[2])
    inv_mp = (1.0 / P[MPF], 1.0 / P[MPF + 1], 1.0 / P[MPF + 2])
    lb = (P[LB], P[LB + 1], P[LB + 2], P[LB + 3], P[LB + 4], P[LB + 5], P[LB + 6], P[LB + 7], P[LB + 8])
    lp = (P[LP], P[LP + 1], P[LP + 2], P[LP + 3], P[LP + 4], P[LP + 5], P[LP + 6], P[LP + 7], P[LP + 8])
    a_b = v3.mtv(tb, v3.add(v3.scale(1.0 / P[MB], b1), v3.cross(rcb, v3.hadamard(inv_ib, b3))))
    a_p = v3.mtv(tp, v3.add(v3.hadamard(inv_mp, b2), v3.cross(rcp, v3.hadamard(inv_jp, b4))))
    k = v3.matsub(v3.congruence(tb, lb), v3.congruence(tp, lp))
    fc = v3.solve(k, v3.sub(a_p, a_b))
    fb = v3.mv(tb, fc)
    fp = v3.mv(tp, fc)
    dob = v3.hadamard(inv_ib, v3.add(b3, v3.cross(rcb, fb)))
    dop = v3.hadamard(inv_jp, v3.sub(b4, v3.cross(rcp, fp)))
    dvc = v3.add(a_b, v3.mtv(tb, v3.mv(lb, fb)))
    return dob, dop, dvc, fc


@njit(cache=True, error_model="numpy")
def wrap_angle(a):
    """Angle to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@_inline
def row(P, i):
    """Parameter row of state i: shared (one row) or per state."""
    return i if P.shape[0] > 1 else 0


# a compiled call, not inlined into Numba's IR: RK4's four stages each inlined the whole model, and the
# kernels compiled in about 60 s each on a fresh install (4 s now); LLVM inlines the call itself, the
# results are bit-identical and the step as fast (benchmarks/step_speed.py, docs/CHANGELOG.md 0.2.0)
@_jit
def derivative(x, ds, da, w, P, knots, coef, levels, out):
    """Write d(state)/dt into `out` (Eqs. 1-4); return the joint force Fc."""
    tb, tp, b1, b2, b3, b4, trig = eq4_rhs(x, ds, da, w, P, knots, coef, levels)
    dob, dop, dvc, fc = solve_eq4(tb, tp, b1, b2, b3, b4, P)
    out[0], out[1], out[2] = x[15], x[16], x[17]                      # Eq. 1
    out[3], out[4], out[5] = euler_rates(trig[0], x[9], x[10], x[11])     # Eq. 2
    out[6], out[7], out[8] = euler_rates(trig[1], x[12], x[13], x[14])    # Eq. 3
    out[9], out[10], out[11] = dob
    out[12], out[13], out[14] = dop
    out[15], out[16], out[17] = dvc
    return fc


@_jit
def derivative_rows(X, U, W, P, knots, coef, levels, XDOT, FC, start, stop):
    for i in range(start, stop):
        FC[i, 0], FC[i, 1], FC[i, 2] = derivative(X[i], U[i, 0], U[i, 1], W[i], P[row(P, i)], knots, coef,
                                                  levels, XDOT[i])


@_jit
def derivative_batch(X, U, W, P, knots, coef, levels, XDOT, FC):
    """Derivatives of every row; P holds one parameter row or one per state."""
    derivative_rows(X, U, W, P, knots, coef, levels, XDOT, FC, 0, X.shape[0])


@njit(cache=True, parallel=True, error_model="numpy")
def derivative_batch_parallel(X, U, W, P, knots, coef, levels, XDOT, FC, n_chunks):
    """`derivative_batch` split over threads in `n_chunks` contiguous blocks."""
    n = X.shape[0]
    for c in prange(n_chunks):
        derivative_rows(X, U, W, P, knots, coef, levels, XDOT, FC, c * n // n_chunks, (c + 1) * n // n_chunks)


@_inline
def rk4_one(x, u, w, dt, P, knots, coef, levels, k, xs, out):
    """One classical RK4 step; u holds the controls at t, t + dt/2, t + dt (3, 2).
    k (4, 18) and xs (18,) are scratch. Returns Fc at the start of the step."""
    n = x.shape[0]
    h2 = 0.5 * dt
    f0, f1, f2 = derivative(x, u[0, 0], u[0, 1], w, P, knots, coef, levels, k[0])
    for j in range(n):
        xs[j] = x[j] + h2 * k[0, j]
    derivative(xs, u[1, 0], u[1, 1], w, P, knots, coef, levels, k[1])
    for j in range(n):
        xs[j] = x[j] + h2 * k[1, j]
    derivative(xs, u[1, 0], u[1, 1], w, P, knots, coef, levels, k[2])
    for j in range(n):
        xs[j] = x[j] + dt * k[2, j]
    derivative(xs, u[2, 0], u[2, 1], w, P, knots, coef, levels, k[3])
    h6 = dt / 6.0
    for j in range(n):
        out[j] = x[j] + h6 * (k[0, j] + 2.0 * (k[1, j] + k[2, j]) + k[3, j])
    return f0, f1, f2


@_jit
def rk4_rows(X, U, W, dt, P, knots, coef, levels, OUT, FC, start, stop):
    k = np.empty((4, X.shape[1]))
    xs = np.empty(X.shape[1])
    for i in range(start, stop):
        FC[i, 0], FC[i, 1], FC[i, 2] = rk4_one(X[i], U[i], W[i], dt, P[row(P, i)], knots, coef, levels,
                                               k, xs, OUT[i])


@_jit
def rk4_batch(X, U, W, dt, P, knots, coef, levels, OUT, FC):
    """RK4 step of every row of X (N, 18); U (N, 3, 2) stage controls, W (N, 3) wind,
    P (1, N_PACKED) shared or (N, N_PACKED) per-row parameters."""
    rk4_rows(X, U, W, dt, P, knots, coef, levels, OUT, FC, 0, X.shape[0])


@_jit
def rk4_run(states, stages, w, dt, P, knots, coef, levels, FC):
    """RK4 steps from states[0] under stage controls `stages` (n, 3, 2) into states[1:], the joint
    force at each step's start into FC (n, 3); w (3,) steady wind, P one parameter row. Returns the
    steps taken before a non-finite state (n when none), or -1 when states[0] is not finite."""
    for j in range(states.shape[1]):
        if not math.isfinite(states[0, j]):
            return -1
    k4 = np.empty((4, states.shape[1]))
    xs = np.empty(states.shape[1])
    for k in range(stages.shape[0]):
        FC[k, 0], FC[k, 1], FC[k, 2] = rk4_one(states[k], stages[k], w, dt, P[0], knots, coef, levels, k4, xs,
                                               states[k + 1])
        for j in range(states.shape[1]):
            if not math.isfinite(states[k + 1, j]):
                return k
    return stages.shape[0]


@_jit
def rk4_state(x, ds, da, dt, P, knots, coef, levels):
    """One RK4 step of one state under held controls in still air: (next state, Fc at the start,
    `rk4_run`'s code: -1 when x is not finite). A thin wrapper: one call from Python."""
    states = np.empty((2, x.shape[0]))
    states[0] = x
    stages = np.empty((1, 3, 2))
    for s in range(3):
        stages[0, s, 0] = ds
        stages[0, s, 1] = da
    fc = np.empty((1, 3))
    code = rk4_run(states, stages, np.zeros(3), dt, P, knots, coef, levels, fc)
    return states[1], fc[0], code


@njit(cache=True, parallel=True, error_model="numpy")
def rk4_batch_parallel(X, U, W, dt, P, knots, coef, levels, OUT, FC, n_chunks):
    """`rk4_batch` split over threads in `n_chunks` contiguous blocks."""
    n = X.shape[0]
    for c in prange(n_chunks):
        rk4_rows(X, U, W, dt, P, knots, coef, levels, OUT, FC,
                 c * n // n_chunks, (c + 1) * n // n_chunks)


OUTPUT_NAMES = ("alpha_p", "beta_p", "gamma", "Vp", "Vb", "alpha_b",
                "x_b", "y_b", "z_b", "x_p", "y_p", "z_p")


@_jit
def outputs_batch(X, W, P, OUT):
    """Eq. 18-19 quantities and both CG positions for every row of X.

    gamma is the glide angle, positive in descent (minus the flight-path angle
    that Eq. 19 prints). CG positions: C + Tb^T Rcb and C + Tp^T Rcp.
    """
    for i in range(X.shape[0]):
        x = X[i]
        tb, tp, _, _, vb, vp, _ = body_velocities(x, W[i], P[row(P, i)])
        vpn, alpha, beta = air_angles(vp)
        vbn = math.sqrt(v3.dot(vb, vb))
        phi, theta = x[6], x[7]
        sin_fpa = (math.cos(alpha) * math.cos(beta) * math.sin(theta)
                   - math.sin(beta) * math.sin(phi) * math.cos(theta)
                   - math.sin(alpha) * math.cos(beta) * math.cos(phi) * math.cos(theta))
        p = P[row(P, i)]
        rb = v3.mtv(tb, (0.0, 0.0, p[RB]))
        rp = v3.mtv(tp, (p[RCPX], 0.0, p[RCPZ]))
        OUT[i, 0] = alpha
        OUT[i, 1] = beta
        OUT[i, 2] = -math.asin(min(1.0, max(-1.0, sin_fpa)))
        OUT[i, 3] = vpn
        OUT[i, 4] = vbn
        OUT[i, 5] = math.atan2(vb[2], vb[0])
        for j in range(3):
            OUT[i, 6 + j] = x[j] + rb[j]
            OUT[i, 9 + j] = x[j] + rp[j]
