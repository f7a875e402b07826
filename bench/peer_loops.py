"""The closed loop a user would write without auvtrack: Numba and JAX versions of one benchmark.

The loop is the paper's Controller 2+ (hierarchical RISE, eqs. 12, 13, 28, 29, with the
sign-corrected eq. 13 of docs) on the 25 s helix (eq. 48), integrated by RK4 with the attitude
as a unit quaternion, exactly as ``cpp/include/auvtrack/simulate.hpp`` and ``rk4.hpp`` do it:
the same formulas in the same order, so the results agree with ``auvtrack.simulate`` to
rounding (bench/bench_peers.py checks it). Three versions:

- ``numba_general``: @njit, the general model (6x6 M^-1, D_l, and G(R)); records the 39 doubles
  of every sample that ``auvtrack.simulate`` records (t, p, R, V, u, p_d, R_d and both errors);
- ``numba_diagonal``: @njit, the diagonal-M shortcut a user would take for ODIN (M, D_l diagonal,
  G(R) = 0), no recording, only the final state;
- ``jax_batch``: jax.jit of a lax.fori_loop, vmapped over a batch of initial states (general
  model, float64), only the final states.

This module is only for the benchmarks (numba and jax are bench-only dependencies); nothing in
the package imports it.
"""

from __future__ import annotations

import math

import numpy as np

# Controller 2+ gains (paper Section 5.1) and the helix (eq. 48), as auvtrack's defaults.
K1, K2, K, BETA0 = 1.0, 0.70710678118654752, 200.0, 20.0
RADIUS, RATE, CLIMB = 2.0, 0.1, 0.05
ROOT8 = 2.0 * math.sqrt(2.0)
RECORD_WIDTH = 39  # t, p (3), R (9), V (6), u (6), p_d (3), R_d (9), |e_p|, dtheta


def vehicle_arrays(vehicle) -> dict:
    """The model's constants from an ``auvtrack.Vehicle``: M^-1 as the C++ forms it (LLT)."""
    M = np.array(vehicle.M, dtype=float)
    L = np.linalg.cholesky(M)
    Minv = np.linalg.solve(L.T, np.linalg.solve(L, np.eye(6)))
    W, B = float(vehicle.W), float(vehicle.B)
    arm = W * np.asarray(vehicle.r_g, dtype=float) - B * np.asarray(vehicle.r_b, dtype=float)
    return {
        "M": M,
        "Minv": Minv,
        "Dl": np.array(vehicle.D_linear, dtype=float),
        "Dq": np.array(vehicle.D_quadratic, dtype=float),
        "net_weight": W - B,
        "arm": arm,
    }


def build_numba():
    """Compiles the two Numba loops; returns (numba_general, numba_diagonal)."""
    from numba import njit

    @njit(inline="always")
    def rot_of_q(q, s2, R):
        # 2 / |q|^2 in place of 2: the rotation of q / |q| (rk4.hpp, rotation_of_quaternion)
        s = 2.0 / s2
        x, y, z, w = q[0], q[1], q[2], q[3]
        xs, ys, zs = x * s, y * s, z * s
        wx, wy, wz = w * xs, w * ys, w * zs
        xx, xy, xz = x * xs, x * ys, x * zs
        yy, yz, zz = y * ys, y * zs, z * zs
        R[0, 0] = 1.0 - (yy + zz)
        R[0, 1] = xy - wz
        R[0, 2] = xz + wy
        R[1, 0] = xy + wz
        R[1, 1] = 1.0 - (xx + zz)
        R[1, 2] = yz - wx
        R[2, 0] = xz - wy
        R[2, 1] = yz + wx
        R[2, 2] = 1.0 - (xx + yy)

    @njit(inline="always")
    def unit_rot(q, R):
        # Eigen's toRotationMatrix of a unit quaternion (what the controller sees)
        x, y, z, w = q[0], q[1], q[2], q[3]
        tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
        twx, twy, twz = tx * w, ty * w, tz * w
        txx, txy, txz = tx * x, ty * x, tz * x
        tyy, tyz, tzz = ty * y, tz * y, tz * z
        R[0, 0] = 1.0 - (tyy + tzz)
        R[0, 1] = txy - twz
        R[0, 2] = txz + twy
        R[1, 0] = txy + twz
        R[1, 1] = 1.0 - (txx + tzz)
        R[1, 2] = tyz - twx
        R[2, 0] = txz - twy
        R[2, 1] = tyz + twx
        R[2, 2] = 1.0 - (txx + tyy)

    @njit(inline="always")
    def accel_general(par, R, V, u, out, mv, net, c):
        M, Minv, Dl, Dq, nw, arm = par
        for i in range(6):
            acc = M[i, 0] * V[0]
            for j in range(1, 6):
                acc += M[i, j] * V[j]
            mv[i] = acc
        v0, v1, v2, w0, w1, w2 = V[0], V[1], V[2], V[3], V[4], V[5]
        a0, a1, a2, b0, b1, b2 = mv[0], mv[1], mv[2], mv[3], mv[4], mv[5]
        c[0] = w1 * a2 - w2 * a1
        c[1] = w2 * a0 - w0 * a2
        c[2] = w0 * a1 - w1 * a0
        c[3] = (v1 * a2 - v2 * a1) + (w1 * b2 - w2 * b1)
        c[4] = (v2 * a0 - v0 * a2) + (w2 * b0 - w0 * b2)
        c[5] = (v0 * a1 - v1 * a0) + (w0 * b1 - w1 * b0)
        for i in range(6):
            acc = Dl[i, 0] * V[0]
            for j in range(1, 6):
                acc += Dl[i, j] * V[j]
            damp = acc + Dq[i] * abs(V[i]) * V[i]
            net[i] = u[i] - c[i] - damp
        k0, k1_, k2_ = R[2, 0], R[2, 1], R[2, 2]
        r0, r1, r2 = arm[0], arm[1], arm[2]
        net[0] -= -nw * k0
        net[1] -= -nw * k1_
        net[2] -= -nw * k2_
        net[3] -= -(r1 * k2_ - r2 * k1_)
        net[4] -= -(r2 * k0 - r0 * k2_)
        net[5] -= -(r0 * k1_ - r1 * k0)
        for i in range(6):
            net[i] -= 0.0  # the disturbance d = 0, as simulate() subtracts it
        for i in range(6):
            acc = Minv[i, 0] * net[0]
            for j in range(1, 6):
                acc += Minv[i, j] * net[j]
            out[i] = acc

    @njit(inline="always")
    def accel_diagonal(par, R, V, u, out, mv, net, c):
        m, minv, dl, Dq = par
        v0, v1, v2, w0, w1, w2 = V[0], V[1], V[2], V[3], V[4], V[5]
        a0, a1, a2 = m[0] * v0, m[1] * v1, m[2] * v2
        b0, b1, b2 = m[3] * w0, m[4] * w1, m[5] * w2
        c0 = w1 * a2 - w2 * a1
        c1 = w2 * a0 - w0 * a2
        c2 = w0 * a1 - w1 * a0
        c3 = (v1 * a2 - v2 * a1) + (w1 * b2 - w2 * b1)
        c4 = (v2 * a0 - v0 * a2) + (w2 * b0 - w0 * b2)
        c5 = (v0 * a1 - v1 * a0) + (w0 * b1 - w1 * b0)
        cs = (c0, c1, c2, c3, c4, c5)
        for i in range(6):
            damp = dl[i] * V[i] + Dq[i] * abs(V[i]) * V[i]
            out[i] = minv[i] * (((u[i] - cs[i]) - damp) - 0.0)

    def make_loop(accel, record):
        @njit
        def loop(par, p0, V0, n, dt, rec):
            q = np.array([0.0, 0.0, 0.0, 1.0])  # R(0) = I
            p = p0.copy()
            V = V0.copy()
            R = np.eye(3)
            e0 = np.zeros(6)
            integ = np.zeros(6)
            sign_int = 0.0
            first = True
            u = np.zeros(6)
            e = np.zeros(6)
            sg = np.zeros(6)
            Vr = np.zeros(6)
            # every scratch array once, outside the loop (no allocation per step)
            E = np.empty((3, 3))
            qe = np.empty(4)
            kq = np.empty((4, 4))
            kp = np.empty((4, 3))
            kv = np.empty((4, 6))
            qs = np.empty(4)
            Vs = np.empty(6)
            Rs = np.empty((3, 3))
            mv, net, cw = np.empty(6), np.empty(6), np.empty(6)
            for kk in range(n + 1):
                t = kk * dt
                # the helix reference (eq. 48): R_d = R_z(-a), p_d, v_d, w_d
                a = RATE * t
                ca, sa = math.cos(-a), math.sin(-a)
                pd0, pd1, pd2 = RADIUS * math.sin(a), RADIUS * math.cos(a), CLIMB * t
                vd0, vd1, vd2 = RADIUS * RATE, 0.0, CLIMB
                wd2 = -RATE
                # Controller 2+: eq. (12), v_r = R^T R_d v_d - k1 g(|e_p|) R^T e_p
                ep0, ep1, ep2 = p[0] - pd0, p[1] - pd1, p[2] - pd2
                nrm = math.sqrt(ep0 * ep0 + ep1 * ep1 + ep2 * ep2)
                em = math.expm1(-nrm)
                if nrm < 1e-4:
                    g = 1.0 - nrm * (0.5 - nrm * (1.0 / 6.0 - nrm / 24.0))
                else:
                    g = -em / nrm
                # R_d v_d (R_d = [[c, -s, 0], [s, c, 0], [0, 0, 1]])
                x0 = ca * vd0 - sa * vd1
                x1 = sa * vd0 + ca * vd1
                x2 = vd2
                for i in range(3):
                    Vr[i] = (R[0, i] * x0 + R[1, i] * x1 + R[2, i] * x2) - K1 * g * (
                        R[0, i] * ep0 + R[1, i] * ep1 + R[2, i] * ep2
                    )
                # eq. (13) (sign-corrected) through the quaternion of E = R_d^T R
                for i in range(3):
                    E[0, i] = ca * R[0, i] + sa * R[1, i]
                    E[1, i] = -sa * R[0, i] + ca * R[1, i]
                    E[2, i] = R[2, i]
                tr = E[0, 0] + E[1, 1] + E[2, 2]
                if tr > 0.0:
                    tt = math.sqrt(tr + 1.0)
                    qe[3] = 0.5 * tt
                    tt = 0.5 / tt
                    qe[0] = (E[2, 1] - E[1, 2]) * tt
                    qe[1] = (E[0, 2] - E[2, 0]) * tt
                    qe[2] = (E[1, 0] - E[0, 1]) * tt
                else:
                    i = 0
                    if E[1, 1] > E[0, 0]:
                        i = 1
                    if E[2, 2] > E[i, i]:
                        i = 2
                    j = (i + 1) % 3
                    k = (j + 1) % 3
                    tt = math.sqrt(E[i, i] - E[j, j] - E[k, k] + 1.0)
                    qe[i] = 0.5 * tt
                    tt = 0.5 / tt
                    qe[3] = (E[k, j] - E[j, k]) * tt
                    qe[j] = (E[j, i] + E[i, j]) * tt
                    qe[k] = (E[k, i] + E[i, k]) * tt
                if qe[3] < 0.0:
                    for i in range(4):
                        qe[i] = -qe[i]
                Vr[3] = -2.0 * K2 * (ROOT8 * qe[0]) + 0.0
                Vr[4] = -2.0 * K2 * (ROOT8 * qe[1]) + 0.0
                Vr[5] = -2.0 * K2 * (ROOT8 * qe[2]) + wd2
                # eqs. (28), (29)
                for i in range(6):
                    e[i] = Vr[i] - V[i]
                    sg[i] = 1.0 if e[i] > 0.0 else (-1.0 if e[i] < 0.0 else 0.0)
                if first:
                    for i in range(6):
                        e0[i] = e[i]
                esg = 0.0
                e0sg = 0.0
                for i in range(6):
                    esg += e[i] * sg[i]
                    s0 = 1.0 if e0[i] > 0.0 else (-1.0 if e0[i] < 0.0 else 0.0)
                    e0sg += e0[i] * s0
                beta = BETA0 + esg - e0sg + sign_int
                for i in range(6):
                    u[i] = K * (e[i] - e0[i]) + integ[i]
                for i in range(6):
                    integ[i] = integ[i] + dt * (K * e[i] + beta * sg[i])
                sign_int = sign_int + dt * esg
                first = False
                if record:
                    r = rec[kk]
                    r[0] = t
                    r[1:4] = p
                    for i in range(3):
                        for j in range(3):
                            r[4 + 3 * i + j] = R[i, j]
                    r[13:19] = V
                    r[19:25] = u
                    r[25], r[26], r[27] = pd0, pd1, pd2
                    r[28], r[29], r[30] = ca, -sa, 0.0
                    r[31], r[32], r[33] = sa, ca, 0.0
                    r[34], r[35], r[36] = 0.0, 0.0, 1.0
                    r[37] = nrm
                    # dtheta = atan2(|vee(E - E^T)| / 2, (tr E - 1) / 2) of R_d^T R
                    s0_ = E[2, 1] - E[1, 2]
                    s1_ = E[0, 2] - E[2, 0]
                    s2_ = E[1, 0] - E[0, 1]
                    r[38] = math.atan2(
                        0.5 * math.sqrt(s0_ * s0_ + s1_ * s1_ + s2_ * s2_), 0.5 * (tr - 1.0)
                    )
                if kk == n:
                    break
                # RK4 on (q, p, V) with u held (rk4.hpp)
                h2 = 0.5 * dt
                qs[:] = q
                Vs[:] = V
                for st in range(4):
                    rot_of_q(qs, qs[0] ** 2 + qs[1] ** 2 + qs[2] ** 2 + qs[3] ** 2, Rs)
                    x, y, z, w = qs[0], qs[1], qs[2], qs[3]
                    o0, o1, o2 = Vs[3], Vs[4], Vs[5]
                    kq[st, 0] = 0.5 * ((w * o0 + y * o2) - z * o1)
                    kq[st, 1] = 0.5 * ((w * o1 + z * o0) - x * o2)
                    kq[st, 2] = 0.5 * ((w * o2 + x * o1) - y * o0)
                    kq[st, 3] = 0.5 * ((-x * o0 - y * o1) - z * o2)
                    for i in range(3):
                        kp[st, i] = Rs[i, 0] * Vs[0] + Rs[i, 1] * Vs[1] + Rs[i, 2] * Vs[2]
                    accel(par, Rs, Vs, u, kv[st], mv, net, cw)
                    hh = h2 if st < 2 else dt
                    if st < 3:
                        for i in range(4):
                            qs[i] = q[i] + hh * kq[st, i]
                        for i in range(6):
                            Vs[i] = V[i] + hh * kv[st, i]
                w6 = dt / 6.0
                for i in range(4):
                    q[i] = q[i] + w6 * (((kq[0, i] + 2.0 * kq[1, i]) + 2.0 * kq[2, i]) + kq[3, i])
                nq = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
                for i in range(4):
                    q[i] /= nq
                for i in range(3):
                    p[i] = p[i] + w6 * (((kp[0, i] + 2.0 * kp[1, i]) + 2.0 * kp[2, i]) + kp[3, i])
                for i in range(6):
                    V[i] = V[i] + w6 * (((kv[0, i] + 2.0 * kv[1, i]) + 2.0 * kv[2, i]) + kv[3, i])
                unit_rot(q, R)
            return q, p, V

        return loop

    return make_loop(accel_general, True), make_loop(accel_diagonal, False)


def general_params(arrays: dict) -> tuple:
    """The parameter tuple of numba_general."""
    a = arrays
    return (a["M"], a["Minv"], a["Dl"], a["Dq"], float(a["net_weight"]), a["arm"])


def diagonal_params(arrays: dict) -> tuple:
    """The parameter tuple of numba_diagonal (only valid for a diagonal M and D_l, G = 0)."""
    a = arrays
    for name in ("M", "Minv", "Dl"):
        off = a[name] - np.diag(np.diag(a[name]))
        if np.any(off != 0.0):
            raise ValueError(f"numba_diagonal needs a diagonal {name}")
    if a["net_weight"] != 0.0 or np.any(a["arm"] != 0.0):
        raise ValueError("numba_diagonal needs G(R) = 0")
    return (np.diag(a["M"]).copy(), np.diag(a["Minv"]).copy(), np.diag(a["Dl"]).copy(), a["Dq"])


def build_jax(arrays: dict, n: int, dt: float):
    """jax.jit(vmap(loop)) over initial (p0 (runs, 3), V0 (runs, 6)); returns final (q, p, V)."""
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp
    from jax import lax

    M = jnp.asarray(arrays["M"])
    Minv = jnp.asarray(arrays["Minv"])
    Dl = jnp.asarray(arrays["Dl"])
    Dq = jnp.asarray(arrays["Dq"])
    nw = float(arrays["net_weight"])
    arm = jnp.asarray(arrays["arm"])

    def rot_of_q(q):
        s = 2.0 / jnp.dot(q, q)
        x, y, z, w = q[0], q[1], q[2], q[3]
        xs, ys, zs = x * s, y * s, z * s
        wx, wy, wz = w * xs, w * ys, w * zs
        xx, xy, xz = x * xs, x * ys, x * zs
        yy, yz, zz = y * ys, y * zs, z * zs
        return jnp.array(
            [
                [1.0 - (yy + zz), xy - wz, xz + wy],
                [xy + wz, 1.0 - (xx + zz), yz - wx],
                [xz - wy, yz + wx, 1.0 - (xx + yy)],
            ]
        )

    def unit_rot(q):
        x, y, z, w = q[0], q[1], q[2], q[3]
        tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
        twx, twy, twz = tx * w, ty * w, tz * w
        txx, txy, txz = tx * x, ty * x, tz * x
        tyy, tyz, tzz = ty * y, tz * y, tz * z
        return jnp.array(
            [
                [1.0 - (tyy + tzz), txy - twz, txz + twy],
                [txy + twz, 1.0 - (txx + tzz), tyz - twx],
                [txz - twy, tyz + twx, 1.0 - (txx + tyy)],
            ]
        )

    def accel(R, V, u):
        mv = M @ V
        a, b = mv[:3], mv[3:]
        v, w = V[:3], V[3:]
        c = jnp.concatenate([jnp.cross(w, a), jnp.cross(v, a) + jnp.cross(w, b)])
        damp = Dl @ V + Dq * jnp.abs(V) * V
        k = R[2, :]
        g = -jnp.concatenate([nw * k, jnp.cross(arm, k)])
        return Minv @ (u - c - damp - g)

    def quat_of(E):
        # Shepperd's method (Eigen's branch structure), then q_w >= 0
        tr = E[0, 0] + E[1, 1] + E[2, 2]
        tt = jnp.sqrt(jnp.maximum(tr + 1.0, 1e-300))
        pos = jnp.array(
            [
                (E[2, 1] - E[1, 2]) * (0.5 / tt),
                (E[0, 2] - E[2, 0]) * (0.5 / tt),
                (E[1, 0] - E[0, 1]) * (0.5 / tt),
                0.5 * tt,
            ]
        )

        def branch(i):
            j, k = (i + 1) % 3, (i + 2) % 3
            t2 = jnp.sqrt(jnp.maximum(E[i, i] - E[j, j] - E[k, k] + 1.0, 1e-300))
            qq = jnp.zeros(4)
            qq = qq.at[i].set(0.5 * t2)
            qq = qq.at[3].set((E[k, j] - E[j, k]) * (0.5 / t2))
            qq = qq.at[j].set((E[j, i] + E[i, j]) * (0.5 / t2))
            return qq.at[k].set((E[k, i] + E[i, k]) * (0.5 / t2))

        i1 = jnp.where(E[1, 1] > E[0, 0], 1, 0)
        i2 = jnp.where(E[2, 2] > jnp.where(i1 == 1, E[1, 1], E[0, 0]), 2, i1)
        neg = jnp.where(i2 == 0, branch(0), jnp.where(i2 == 1, branch(1), branch(2)))
        q = jnp.where(tr > 0.0, pos, neg)
        return jnp.where(q[3] < 0.0, -q, q)

    def sgn(x):
        return jnp.where(x > 0.0, 1.0, jnp.where(x < 0.0, -1.0, 0.0))

    def body(kk, carry):
        q, p, V, R, e0, integ, sign_int, first = carry
        t = kk * dt
        a = RATE * t
        ca, sa = jnp.cos(-a), jnp.sin(-a)
        Rd = jnp.array([[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]])
        pd = jnp.array([RADIUS * jnp.sin(a), RADIUS * jnp.cos(a), CLIMB * t])
        vd = jnp.array([RADIUS * RATE, 0.0, CLIMB])
        ep = p - pd
        nrm = jnp.sqrt(jnp.dot(ep, ep))
        em = jnp.expm1(-nrm)
        g = jnp.where(
            nrm < 1e-4,
            1.0 - nrm * (0.5 - nrm * (1.0 / 6.0 - nrm / 24.0)),
            -em / jnp.maximum(nrm, 1e-300),
        )
        v_r = R.T @ (Rd @ vd) - K1 * g * (R.T @ ep)
        qe = quat_of(Rd.T @ R)
        w_r = -2.0 * K2 * (ROOT8 * qe[:3]) + jnp.array([0.0, 0.0, -RATE])
        e = jnp.concatenate([v_r, w_r]) - V
        sg = sgn(e)
        e0 = jnp.where(first, e, e0)
        beta = BETA0 + jnp.dot(e, sg) - jnp.dot(e0, sgn(e0)) + sign_int
        u = K * (e - e0) + integ
        integ = integ + dt * (K * e + beta * sg)
        sign_int = sign_int + dt * jnp.dot(e, sg)

        def rate(qs, Vs):
            Rs = rot_of_q(qs)
            x, y, z, w = qs[0], qs[1], qs[2], qs[3]
            o0, o1, o2 = Vs[3], Vs[4], Vs[5]
            dq = 0.5 * jnp.array(
                [
                    (w * o0 + y * o2) - z * o1,
                    (w * o1 + z * o0) - x * o2,
                    (w * o2 + x * o1) - y * o0,
                    (-x * o0 - y * o1) - z * o2,
                ]
            )
            return dq, Rs @ Vs[:3], accel(Rs, Vs, u)

        h2 = 0.5 * dt
        k1 = rate(q, V)
        k2 = rate(q + h2 * k1[0], V + h2 * k1[2])
        k3 = rate(q + h2 * k2[0], V + h2 * k2[2])
        k4 = rate(q + dt * k3[0], V + dt * k3[2])
        w6 = dt / 6.0

        def comb(y, i):
            return y + w6 * (((k1[i] + 2.0 * k2[i]) + 2.0 * k3[i]) + k4[i])

        qn = comb(q, 0)
        qn = qn / jnp.sqrt(jnp.dot(qn, qn))
        return (qn, comb(p, 1), comb(V, 2), unit_rot(qn), e0, integ, sign_int, False)

    def one(p0, V0):
        carry = (
            jnp.array([0.0, 0.0, 0.0, 1.0]),
            p0,
            V0,
            jnp.eye(3),
            jnp.zeros(6),
            jnp.zeros(6),
            jnp.asarray(0.0),
            jnp.asarray(True),
        )
        out = lax.fori_loop(0, n, body, carry)
        return out[0], out[1], out[2]

    return jax.jit(jax.vmap(one))
