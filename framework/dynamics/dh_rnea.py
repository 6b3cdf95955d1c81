"""Compiled (numba) recursive Newton-Euler of a DH chain and its reverse-mode gradient, over many instants.

For weights w (T, n) the kernel returns the torques tau (T, n) and the gradient
of ``phi = sum_i w_i tau_i`` with respect to each instant's joint positions,
velocities and accelerations (T, 3, n): one forward and one backward sweep of
Newton-Euler and their adjoint, O(n) per instant, where the full Jacobian
takes n such sweeps. The torque objective's value and gradient, and the
differences of that gradient its Hessian takes, need no more: the n + 1
gradients an instant of those differences (at the instant's positions and with
each joint moved in turn) come from one call, each keeping the frames and the
forward sweep of the bodies before its joint from the one before it.

Newton-Euler in the base frame (SI units: m, rad, kg; gravity 9.81 m/s^2 along
-z as the base's upward acceleration). Joint k turns about (slides along) the z
axis ``z_k`` of DH frame k through its origin ``o_k``; body k is DH frame k+1
with its mass ``m_k``, centre of mass ``c_k`` and inertia ``I_k`` about it::

    omega_k = omega_{k-1} + qd_k z_k,   alpha_k = alpha_{k-1} + qdd_k z_k + qd_k omega_{k-1} x z_k   (revolute)
    beta_k  = a(o_k) [+ 2 qd_k omega_k x z_k + qdd_k z_k  (prismatic)]
    a(p)    = beta_k + alpha_k x (p - o_k) + omega_k x (omega_k x (p - o_k))   (a point p of body k)
    f_k = m_k a(c_k) + f_{k+1},   n_k = I_k alpha_k + omega_k x I_k omega_k + (c_k - o_k) x m_k a(c_k)
          + n_{k+1} + (o_{k+1} - o_k) x f_{k+1},   tau_k = z_k . n_k  (z_k . f_k prismatic)

with an external force F at the hand point h entering as ``-F`` at h on the last
body. The gradient in the positions comes from the adjoints of the frame
quantities (axes, origins, centres of mass, inertias, the hand point): a
revolute joint j turns everything beyond it about ``(z_j, o_j)``, so
``d phi / d q_j = z_j . sum (x - o_j) x x_bar`` over the points beyond it (plus
the axes' and inertias' terms), a prismatic joint moves them along ``z_j``.
The kernels are compiled on first use and cached on disk
(:mod:`motionpred.framework.numerics.numba_cache`).
"""

from __future__ import annotations

import math

import numpy as np
from motionpred.framework.numerics import numba_cache  # noqa: F401  (sets the cache folder before numba compiles)
from numba import njit


@njit(cache=True, inline="always")
def _cross(a, b, out):  # pragma: no cover - compiled
    """``out = a x b`` for 3-vectors (out may not alias a or b)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True, inline="always")
def _cross_add(a, b, scale, out):  # pragma: no cover - compiled
    """``out += scale a x b``."""
    out[0] += scale * (a[1] * b[2] - a[2] * b[1])
    out[1] += scale * (a[2] * b[0] - a[0] * b[2])
    out[2] += scale * (a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def _frames(theta, d, a, cos_alpha, sin_alpha, prismatic, base, q, rotations, origins, start):  # pragma: no cover
    """Rotations (n+1, 3, 3) and origins (n+1, 3) of DH frames 0..n for joint values ``q`` (n,) (rad, m).

    Frames 0..``start`` are taken as they are (from an earlier call whose joints before ``start`` were the
    same); ``start`` 0 computes them all."""
    n = q.shape[0]
    if start == 0:
        rotations[0] = base[:3, :3]
        origins[0] = base[:3, 3]
    for k in range(start, n):
        angle = theta[k] + (0.0 if prismatic[k] else q[k])
        offset = d[k] + (q[k] if prismatic[k] else 0.0)
        ct, st = math.cos(angle), math.sin(angle)
        ca, sa = cos_alpha[k], sin_alpha[k]
        for r in range(3):
            c0, c1, c2 = rotations[k, r, 0], rotations[k, r, 1], rotations[k, r, 2]
            origins[k + 1, r] = origins[k, r] + c0 * a[k] * ct + c1 * a[k] * st + c2 * offset
            rotations[k + 1, r, 0] = c0 * ct + c1 * st
            rotations[k + 1, r, 1] = (-c0 * st + c1 * ct) * ca + c2 * sa
            rotations[k + 1, r, 2] = -(-c0 * st + c1 * ct) * sa + c2 * ca


@njit(cache=True)
def rnea_gradients(
    theta,
    d,
    a,
    cos_alpha,
    sin_alpha,
    prismatic,
    tool,
    base,
    mass,
    com,
    inertia,
    force,
    gravity,
    q,
    qd,
    qdd,
    weights,
    tau_scale,
    with_gradient,
    shifted_q,
):  # pragma: no cover - compiled
    """Torques (T, n) and ``d (w . tau) / d (q, qd, qdd)`` (T, V, 3, n) for instants q, qd, qdd (T, n) in SI units.

    The weights of instant t are ``w = weights[t] + tau_scale * tau(t)`` (``tau_scale`` (n,)): with zero
    weights and ``tau_scale = 2 / S^2`` the gradient is that of ``sum_i (tau_i / S_i)^2``. Without
    ``with_gradient`` the sweeps stop at the torques (the gradient is left unset).

    ``shifted_q`` (T, n), or (0, 0) for none (V = 1): V = n + 1 gradients an instant, ``[:, 0]`` at the
    instant's positions and ``[:, j + 1]`` with joint j's replaced by ``shifted_q[:, j]`` (the columns of
    forward differences in the positions; each keeps the frames before its joint from the one before it).
    The torques are the unshifted ones.

    ``mass`` (n,), ``com`` (n, 3) and ``inertia`` (n, 3, 3) are body k's in DH frame k+1 (kg, m, kg m^2),
    ``force`` (3,) the external force at the hand point ``tool`` (m, last frame), N, ``gravity`` m/s^2.
    """
    count, n = q.shape
    variants = n + 1 if shifted_q.shape[0] else 1
    tau_out = np.empty((count, n))
    grad_out = np.empty((count, variants, 3, n))
    q_row = np.empty(n)
    tau_row = np.empty(n)
    rotations = np.empty((n + 1, 3, 3))
    origins = np.empty((n + 1, 3))
    z = np.empty((n, 3))
    c = np.empty((n, 3))
    inertia_w = np.empty((n, 3, 3))
    turned = np.empty((3, 3))
    omega = np.zeros((n + 1, 3))  # omega[k + 1]: body k's; omega[0]: the base's
    alpha = np.zeros((n + 1, 3))
    accel_o = np.zeros((n, 3))  # a(o_k) as a point of body k-1
    beta = np.zeros((n, 3))
    accel_c = np.zeros((n, 3))
    big_f = np.zeros((n, 3))
    big_n = np.zeros((n, 3))
    momentum = np.zeros((n, 3))
    f = np.zeros((n + 1, 3))
    mom = np.zeros((n + 1, 3))
    r = np.empty((n, 3))
    s = np.zeros((n, 3))
    hand = np.empty(3)
    # adjoints
    z_bar = np.zeros((n, 3))
    o_bar = np.zeros((n + 1, 3))
    c_bar = np.zeros((n, 3))
    iota = np.zeros((n, 3))
    f_bar = np.zeros((n + 1, 3))
    mom_bar = np.zeros((n + 1, 3))
    omega_bar = np.zeros((n + 1, 3))
    alpha_bar = np.zeros((n + 1, 3))
    accel_o_bar = np.zeros((n, 3))
    beta_bar = np.zeros(3)
    big_f_bar = np.zeros(3)
    r_bar = np.zeros((n, 3))
    s_bar = np.zeros((n, 3))
    hand_bar = np.zeros(3)
    u = np.empty(3)
    u_bar = np.empty(3)
    tmp = np.empty(3)
    tmp2 = np.empty(3)
    ac_bar = np.empty(3)
    n_bar_big = np.empty(3)
    l_bar = np.empty(3)
    for t in range(count):
        for variant in range(variants):
            q_row[:] = q[t]
            start = 0
            if variant > 0:  # joint j's position shifted: frames 0..j and bodies 0..j-2 as in the previous variant
                q_row[variant - 1] = shifted_q[t, variant - 1]
                start = max(variant - 2, 0)
            _frames(theta, d, a, cos_alpha, sin_alpha, prismatic, base, q_row, rotations, origins, start)
            for k in range(start, n):
                for i in range(3):
                    z[k, i] = rotations[k, i, 2]
                    c[k, i] = origins[k + 1, i]
                    for j in range(3):
                        c[k, i] += rotations[k + 1, i, j] * com[k, j]
                if mass[k] == 0.0:  # a frame that carries no segment
                    continue
                for i in range(3):
                    for m in range(3):
                        turned[i, m] = (
                            rotations[k + 1, i, 0] * inertia[k, 0, m]
                            + rotations[k + 1, i, 1] * inertia[k, 1, m]
                            + rotations[k + 1, i, 2] * inertia[k, 2, m]
                        )
                for i in range(3):
                    for j in range(3):
                        inertia_w[k, i, j] = (
                            turned[i, 0] * rotations[k + 1, j, 0]
                            + turned[i, 1] * rotations[k + 1, j, 1]
                            + turned[i, 2] * rotations[k + 1, j, 2]
                        )
            for i in range(3):
                hand[i] = origins[n, i]
                for j in range(3):
                    hand[i] += rotations[n, i, j] * tool[j]
            # forward sweep (bodies before ``start`` as in the previous variant)
            accel_o[0, 0], accel_o[0, 1], accel_o[0, 2] = 0.0, 0.0, gravity
            for k in range(start, n):
                v, acc = qd[t, k], qdd[t, k]
                for i in range(3):
                    omega[k + 1, i] = omega[k, i]
                    alpha[k + 1, i] = alpha[k, i]
                    beta[k, i] = accel_o[k, i]
                    r[k, i] = c[k, i] - origins[k, i]
                if prismatic[k]:
                    _cross(omega[k + 1], z[k], tmp)
                    for i in range(3):
                        beta[k, i] += 2.0 * v * tmp[i] + acc * z[k, i]
                else:
                    _cross(omega[k], z[k], tmp)
                    for i in range(3):
                        omega[k + 1, i] += v * z[k, i]
                        alpha[k + 1, i] += acc * z[k, i] + v * tmp[i]
                _cross(omega[k + 1], r[k], u)
                _cross(omega[k + 1], u, tmp)
                _cross(alpha[k + 1], r[k], tmp2)
                for i in range(3):
                    accel_c[k, i] = beta[k, i] + tmp2[i] + tmp[i]
                if k + 1 < n:
                    for i in range(3):
                        s[k, i] = origins[k + 1, i] - origins[k, i]
                    _cross(omega[k + 1], s[k], u)
                    _cross(omega[k + 1], u, tmp)
                    _cross(alpha[k + 1], s[k], tmp2)
                    for i in range(3):
                        accel_o[k + 1, i] = beta[k, i] + tmp2[i] + tmp[i]
                for i in range(3):
                    big_f[k, i] = mass[k] * accel_c[k, i]
                    momentum[k, i] = 0.0
                    big_n[k, i] = 0.0
                if mass[k] == 0.0:
                    continue
                for i in range(3):
                    for j in range(3):
                        momentum[k, i] += inertia_w[k, i, j] * omega[k + 1, j]
                        big_n[k, i] += inertia_w[k, i, j] * alpha[k + 1, j]
                _cross_add(omega[k + 1], momentum[k], 1.0, big_n[k])
            # backward sweep
            for i in range(3):
                f[n, i] = -force[i]
                mom[n, i] = 0.0
                tmp[i] = hand[i] - origins[n - 1, i]
            _cross(tmp, f[n], mom[n])  # the hand force's moment about o_{n-1}; s_{n-1} = 0 carries it
            for k in range(n - 1, -1, -1):
                for i in range(3):
                    f[k, i] = big_f[k, i] + f[k + 1, i]
                    mom[k, i] = big_n[k, i] + mom[k + 1, i]
                _cross_add(r[k], big_f[k], 1.0, mom[k])
                _cross_add(s[k], f[k + 1], 1.0, mom[k])
                source = f[k] if prismatic[k] else mom[k]
                tau_row[k] = z[k, 0] * source[0] + z[k, 1] * source[1] + z[k, 2] * source[2]
            if variant == 0:
                tau_out[t] = tau_row
            if not with_gradient:
                continue
            # adjoint of the backward sweep, k ascending
            f_bar[:] = 0.0
            mom_bar[:] = 0.0
            z_bar[:] = 0.0
            o_bar[:] = 0.0
            c_bar[:] = 0.0
            r_bar[:] = 0.0
            s_bar[:] = 0.0
            omega_bar[:] = 0.0
            alpha_bar[:] = 0.0
            accel_o_bar[:] = 0.0
            hand_bar[:] = 0.0
            for k in range(n):
                w = weights[t, k] + tau_scale[k] * tau_row[k]
                source = f[k] if prismatic[k] else mom[k]
                target = f_bar[k] if prismatic[k] else mom_bar[k]
                for i in range(3):
                    z_bar[k, i] += w * source[i]
                    target[i] += w * z[k, i]
                # mom_k = N_k + r_k x F_k + mom_{k+1} + s_k x f_{k+1};  f_k = F_k + f_{k+1}
                for i in range(3):
                    mom_bar[k + 1, i] += mom_bar[k, i]
                    f_bar[k + 1, i] += f_bar[k, i]
                _cross_add(big_f[k], mom_bar[k], 1.0, r_bar[k])
                if k + 1 < n:  # s_{n-1} is zero: the hand force carries its own moment arm
                    _cross_add(f[k + 1], mom_bar[k], 1.0, s_bar[k])
                    _cross_add(mom_bar[k], s[k], 1.0, f_bar[k + 1])
            # the hand force: mom_n = (h - o_{n-1}) x (-F)
            _cross(f[n], mom_bar[n], tmp)
            for i in range(3):
                hand_bar[i] += tmp[i]
                o_bar[n - 1, i] -= tmp[i]
            # adjoint of the forward sweep, k descending
            for k in range(n - 1, -1, -1):
                v, acc = qd[t, k], qdd[t, k]
                for i in range(3):
                    beta_bar[i] = 0.0
                # F_k = m a(c_k): a_bar(c_k) = m (F_bar + mom_bar x r)
                for i in range(3):
                    big_f_bar[i] = f_bar[k, i]
                _cross_add(mom_bar[k], r[k], 1.0, big_f_bar)
                for i in range(3):
                    ac_bar[i] = mass[k] * big_f_bar[i]
                    n_bar_big[i] = mom_bar[k, i]
                # N = I alpha + omega x L, L = I omega
                iota[k, :] = 0.0
                if mass[k] != 0.0:
                    _cross(n_bar_big, omega[k + 1], l_bar)  # L_bar = N_bar x omega
                    _cross_add(momentum[k], n_bar_big, 1.0, omega_bar[k + 1])
                    for i in range(3):
                        for j in range(3):
                            alpha_bar[k + 1, i] += inertia_w[k, j, i] * n_bar_big[j]
                            omega_bar[k + 1, i] += inertia_w[k, j, i] * l_bar[j]
                    # iota_k: the inertia's adjoint turned, (I y) x x + (I x) x y for each outer product x (x) y
                    for pair in range(2):
                        x_vec = n_bar_big if pair == 0 else l_bar
                        y_vec = alpha[k + 1] if pair == 0 else omega[k + 1]
                        for i in range(3):
                            tmp[i] = 0.0
                            tmp2[i] = 0.0
                            for j in range(3):
                                tmp[i] += inertia_w[k, i, j] * y_vec[j]
                                tmp2[i] += inertia_w[k, i, j] * x_vec[j]
                        _cross_add(tmp, x_vec, 1.0, iota[k])
                        _cross_add(tmp2, y_vec, 1.0, iota[k])
                # a(p) = beta + alpha x e + omega x (omega x e), for (p, e) = (c_k, r_k) and (o_{k+1}, s_k)
                for point in range(2):
                    if point == 0:
                        if mass[k] == 0.0:
                            continue
                        e, e_bar, out_bar = r[k], r_bar[k], ac_bar
                    else:
                        if k + 1 >= n:
                            continue
                        e, e_bar, out_bar = s[k], s_bar[k], accel_o_bar[k + 1]
                    _cross(omega[k + 1], e, u)
                    _cross(out_bar, omega[k + 1], u_bar)  # u_bar = out_bar x omega
                    for i in range(3):
                        beta_bar[i] += out_bar[i]
                    _cross_add(e, out_bar, 1.0, alpha_bar[k + 1])
                    _cross_add(out_bar, alpha[k + 1], 1.0, e_bar)
                    _cross_add(u, out_bar, 1.0, omega_bar[k + 1])
                    _cross_add(e, u_bar, 1.0, omega_bar[k + 1])
                    _cross_add(u_bar, omega[k + 1], 1.0, e_bar)
                for i in range(3):
                    accel_o_bar[k, i] += beta_bar[i]
                grad_v = 0.0
                grad_a = 0.0
                if prismatic[k]:
                    # beta += 2 v omega_k x z_k + a z_k
                    _cross(omega[k + 1], z[k], tmp)
                    _cross_add(z[k], beta_bar, 2.0 * v, omega_bar[k + 1])
                    _cross_add(beta_bar, omega[k + 1], 2.0 * v, z_bar[k])
                    for i in range(3):
                        grad_v += 2.0 * tmp[i] * beta_bar[i]
                        grad_a += z[k, i] * beta_bar[i]
                        z_bar[k, i] += acc * beta_bar[i]
                        omega_bar[k, i] += omega_bar[k + 1, i]
                        alpha_bar[k, i] += alpha_bar[k + 1, i]
                else:
                    _cross(omega[k], z[k], tmp)
                    for i in range(3):
                        grad_v += z[k, i] * omega_bar[k + 1, i] + tmp[i] * alpha_bar[k + 1, i]
                        grad_a += z[k, i] * alpha_bar[k + 1, i]
                        z_bar[k, i] += v * omega_bar[k + 1, i] + acc * alpha_bar[k + 1, i]
                        omega_bar[k, i] += omega_bar[k + 1, i]
                        alpha_bar[k, i] += alpha_bar[k + 1, i]
                    _cross_add(z[k], alpha_bar[k + 1], v, omega_bar[k])
                    _cross_add(alpha_bar[k + 1], omega[k], v, z_bar[k])
                grad_out[t, variant, 1, k] = grad_v
                grad_out[t, variant, 2, k] = grad_a
                # r_k = c_k - o_k, s_k = o_{k+1} - o_k
                for i in range(3):
                    c_bar[k, i] += r_bar[k, i]
                    o_bar[k, i] -= r_bar[k, i] + s_bar[k, i]
                    o_bar[k + 1, i] += s_bar[k, i]
            # the positions: joint j moves the frame quantities beyond it
            for i in range(3):
                tmp[i] = hand_bar[i]  # P: sum of the points' adjoints
            _cross(hand, hand_bar, tmp2)  # Q: sum of x cross x_bar
            for i in range(3):
                u[i] = 0.0  # Z: the directions' and inertias' terms
            for j in range(n - 1, -1, -1):
                # beyond joint j: c_j, I_j (body j) and o_{j+1}, z_{j+1} (frame j+1), and all beyond those
                for i in range(3):
                    tmp[i] += c_bar[j, i] + o_bar[j + 1, i]
                    u[i] += iota[j, i]
                _cross_add(c[j], c_bar[j], 1.0, tmp2)
                _cross_add(origins[j + 1], o_bar[j + 1], 1.0, tmp2)
                if j + 1 < n:
                    _cross_add(z[j + 1], z_bar[j + 1], 1.0, u)
                if prismatic[j]:
                    grad_out[t, variant, 0, j] = z[j, 0] * tmp[0] + z[j, 1] * tmp[1] + z[j, 2] * tmp[2]
                else:
                    _cross(origins[j], tmp, u_bar)
                    grad_out[t, variant, 0, j] = (
                        z[j, 0] * (u[0] + tmp2[0] - u_bar[0])
                        + z[j, 1] * (u[1] + tmp2[1] - u_bar[1])
                        + z[j, 2] * (u[2] + tmp2[2] - u_bar[2])
                    )
    return tau_out, grad_out


#: ``shifted_q`` of :func:`rnea_gradients` for no shifted positions.
_NO_SHIFTS = np.zeros((0, 0))


class CompiledDHDynamics:
    """The kernel bound to one DH chain and its bodies (arrays in SI units, copied once, contiguous).

    Parameters
    ----------
    table : DHTable
        Lengths in cm.
    bodies : list of (mass kg, centre of mass m, inertia kg m^2) or None, length n + 1
        Per DH frame 0..n, in that frame's axes (:func:`motionpred.framework.dynamics.segments.body_inertials`);
        frame 0 (the base) takes no torque and is left out.
    force_n : ndarray, shape (3,), or None
        External force at the hand point, base coordinates, N.
    gravity : float
        m/s^2, along -z of the base.
    """

    def __init__(self, table, bodies, force_n: np.ndarray | None, gravity: float) -> None:
        n = table.dof
        mass, com, inertia = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3, 3))
        for k, body in enumerate(bodies[1:]):
            if body is not None:
                mass[k], com[k], inertia[k] = body
        base = np.array(table.base, dtype=np.float64)
        base[:3, 3] *= 0.01
        self._arrays = (
            np.ascontiguousarray(table.theta, dtype=np.float64),
            np.ascontiguousarray(table.d, dtype=np.float64) * 0.01,
            np.ascontiguousarray(table.a, dtype=np.float64) * 0.01,
            np.cos(np.asarray(table.alpha, dtype=np.float64)),
            np.sin(np.asarray(table.alpha, dtype=np.float64)),
            np.ascontiguousarray(table.prismatic, dtype=np.bool_),
            np.ascontiguousarray(table.tool, dtype=np.float64) * 0.01,
            base,
            mass,
            com,
            inertia,
            np.zeros(3) if force_n is None else np.ascontiguousarray(force_n, dtype=np.float64),
            float(gravity),
        )

    def gradients(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, weights: np.ndarray, tau_scale: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Torques (T, n), N m (N), and ``d (w . tau) / d (q, qd, qdd)`` (T, 3, n) for SI samples (T, n),
        ``w = weights + tau_scale * tau`` (weights (T, n), tau_scale (n,))."""
        contiguous = [np.ascontiguousarray(x, dtype=np.float64) for x in (q, qd, qdd, weights, tau_scale)]
        tau, gradient = rnea_gradients(*self._arrays, *contiguous, True, _NO_SHIFTS)  # type: ignore[call-arg]
        return tau, gradient[:, 0]

    def shifted_gradients(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, weights: np.ndarray, shifted_q: np.ndarray
    ) -> np.ndarray:
        """``d (w . tau) / d (q, qd, qdd)`` (T, n + 1, 3, n) at each instant's samples (T, n) as they are
        (``[:, 0]``) and with joint j's position replaced by ``shifted_q[:, j]`` (``[:, j + 1]``), SI units.

        One call for the n + 1 gradients an instant that forward differences in the positions take (the frames
        before the moved joint kept from the last one).
        """
        contiguous = [np.ascontiguousarray(x, dtype=np.float64) for x in (q, qd, qdd, weights, shifted_q)]
        return rnea_gradients(  # type: ignore[call-arg]  # numba's Dispatcher stub
            *self._arrays, *contiguous[:4], np.zeros(q.shape[1]), True, contiguous[4]
        )[1]

    def torques(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Torques (T, n), N m (N), for SI samples (T, n): the sweeps without their adjoint."""
        contiguous = [np.ascontiguousarray(x, dtype=np.float64) for x in (q, qd, qdd)]
        return rnea_gradients(  # type: ignore[call-arg]  # numba's Dispatcher stub
            *self._arrays, *contiguous, np.zeros(q.shape), np.zeros(q.shape[1]), False, _NO_SHIFTS
        )[0]
