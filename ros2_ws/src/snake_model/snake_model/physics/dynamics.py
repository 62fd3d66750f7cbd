"""Planar dynamics with anisotropic friction (paper eqs 8-32: the viscous law of the paper, or
regularised Coulomb friction, snake_model.physics.friction) and the computed-torque yaw control
(eqs 43-52), compiled by Cython at set-up (pure-Python mode: the same file runs uncompiled,
slowly, for debugging).

Coordinates: qbar = [x_h, y_h, theta_1..theta_n] (eq 30), q = [x_h, y_h, theta_1,
phi_1..phi_{n-1}] (eq 32), w = q[:3] the base, phi = q[3:] the yaw joints.

Every matrix of eqs 9-32 is applied as a product, never formed: J_qqbar (eq 31) is a running
sum over the joints, K (eq 6) a running sum over the links, so J v, J^T F and H v = J^T M J v
(eqs 9, 11, 32) cost O(n). The computed torque needs H applied to the three base directions
and to [0, u]; the whole derivative of a state is O(n).
"""

import cython
import numpy as np
from cython.cimports.libc.math import cos, sin, tanh

from snake_model.physics.friction import COULOMB, DEFAULT_LAW, LAWS, SLIP_SPEED, VISCOUS
from snake_model.physics.robot import Robot

COMPILED: bool = cython.compiled  # False: this file runs as plain Python (debugging)


@cython.cclass
class Dynamics:
    """The dynamics of one robot (n, m, l, J) on one friction law, with its work arrays. The
    law (and Coulomb's slip speed epsilon) is fixed when the object is made, once per run: the
    friction kernel takes that law's loop. Not thread-safe. Its C declarations (attributes,
    kernel signatures) are in dynamics.pxd."""

    def __init__(self, robot: Robot, law: int = VISCOUS, epsilon: float = 1.0) -> None:
        n = robot.n
        self.n, self.m, self.l, self.J = n, robot.m, robot.l, robot.J
        if law not in (VISCOUS, COULOMB) or not epsilon > 0.0:
            raise ValueError(f"Dynamics: unknown friction law {law!r} or epsilon {epsilon!r}")
        self.law, self.inv_eps = law, 1.0 / epsilon
        self.s, self.c, self.w = np.zeros(n), np.zeros(n), np.zeros(n)
        self.X, self.Y, self.Fx, self.Fy = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        self.T, self.kx, self.ky = np.zeros(n), np.zeros(n), np.zeros(n)
        self.cols = np.zeros((4, n + 2))
        self.h = np.zeros(n + 2)
        self.v = np.zeros(n + 2)
        self.u = np.zeros(n - 1)

    @cython.cfunc
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def _angles(self, q: cython.double[:]) -> cython.void:
        """s, c of the link angles theta_i = theta_1 + sum_{j<i} phi_j (eq 31)."""
        i: cython.Py_ssize_t
        th: cython.double = q[2]
        for i in range(self.n):
            if i > 0:
                th += q[2 + i]
            self.s[i] = sin(th)
            self.c[i] = cos(th)

    @cython.cfunc
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def _jacobian(self, v: cython.double[:]) -> cython.void:
        """X, Y = J_x, J_y J_qqbar v (eqs 9, 31) and w = the link rates of v (eq 31)."""
        n: cython.Py_ssize_t = self.n
        i: cython.Py_ssize_t
        l: cython.double = self.l  # locals: kept in registers across the stores below
        s: cython.double[::1] = self.s
        c: cython.double[::1] = self.c
        w: cython.double[::1] = self.w
        X: cython.double[::1] = self.X
        Y: cython.double[::1] = self.Y
        x0: cython.double = v[0]
        y0: cython.double = v[1]
        rate: cython.double = 0.0
        run_x: cython.double = 0.0
        run_y: cython.double = 0.0
        a: cython.double
        b: cython.double
        for i in range(n):
            rate += v[2 + i]  # eq 31: theta_dot = J_phi_theta [theta_1_dot, phi_dot]
            w[i] = rate
            a = s[i] * rate
            b = c[i] * rate
            X[i] = x0 - l * (a + 2.0 * run_x)  # eq 9: -l K S_theta theta_dot
            Y[i] = y0 + l * (b + 2.0 * run_y)  # eq 9: l K C_theta theta_dot
            run_x += a
            run_y += b

    @cython.cfunc
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def _transpose(self, Fx: cython.double[::1], Fy: cython.double[::1], T: cython.double[::1],
                   out: cython.double[:]) -> cython.void:
        """out = J_qqbar^T (J_x^T Fx + J_y^T Fy + [0, 0, T]): link forces Fx, Fy and torques T
        to generalised forces in q (eqs 14, 30, 32)."""
        n: cython.Py_ssize_t = self.n
        i: cython.Py_ssize_t
        l: cython.double = self.l
        s: cython.double[::1] = self.s
        c: cython.double[::1] = self.c
        sx: cython.double = 0.0
        sy: cython.double = 0.0
        run_x: cython.double = 0.0
        run_y: cython.double = 0.0
        acc: cython.double = 0.0
        kx: cython.double
        ky: cython.double
        for i in range(n - 1, -1, -1):
            kx = Fx[i] + 2.0 * run_x  # (K^T Fx)_i
            ky = Fy[i] + 2.0 * run_y
            run_x += Fx[i]
            run_y += Fy[i]
            sx += Fx[i]
            sy += Fy[i]
            acc += l * (c[i] * ky - s[i] * kx) + T[i]
            out[2 + i] = acc  # J_phi_theta^T: sum over the links from i to the tail
        out[0] = sx
        out[1] = sy

    @cython.cfunc
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def _inertia_times(self, v: cython.double[::1], out: cython.double[:]) -> cython.void:
        """out = H v = J^T M J v (eqs 11, 32; M = m I, Jbar = J I)."""
        i: cython.Py_ssize_t
        m: cython.double = self.m
        J: cython.double = self.J
        X: cython.double[::1] = self.X
        Y: cython.double[::1] = self.Y
        w: cython.double[::1] = self.w
        Fx: cython.double[::1] = self.Fx
        Fy: cython.double[::1] = self.Fy
        T: cython.double[::1] = self.T
        self._jacobian(v)
        for i in range(self.n):
            Fx[i] = m * X[i]
            Fy[i] = m * Y[i]
            T[i] = J * w[i]
        self._transpose(Fx, Fy, T, out)

    @cython.cfunc
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def _coriolis_friction(self, q_dot: cython.double[:], c_x: cython.double[:],
                           c_y: cython.double[:], c_theta: cython.double[:],
                           W_out: cython.double[:], C_out: cython.double[:]) -> cython.void:
        """W diag(J q_dot) J q_dot (eqs 22, 30) and C q_dot (eqs 12-15, 29) of eq 32."""
        n: cython.Py_ssize_t = self.n
        i: cython.Py_ssize_t
        ml: cython.double = self.m * self.l
        s: cython.double[::1] = self.s
        c: cython.double[::1] = self.c
        w: cython.double[::1] = self.w
        X: cython.double[::1] = self.X
        Y: cython.double[::1] = self.Y
        Fx: cython.double[::1] = self.Fx
        Fy: cython.double[::1] = self.Fy
        T: cython.double[::1] = self.T
        kx: cython.double[::1] = self.kx
        ky: cython.double[::1] = self.ky
        run_x: cython.double = 0.0
        run_y: cython.double = 0.0
        a: cython.double
        b: cython.double
        w2: cython.double
        f_par: cython.double
        f_perp: cython.double
        e: cython.double = self.inv_eps
        lr: cython.double = self.l * e
        self._jacobian(q_dot)  # X, Y: link velocities (eq 8); w: theta_dot
        for i in range(n):
            w2 = w[i] * w[i]
            a = c[i] * w2
            b = s[i] * w2
            # eq 22: script-J diag(qbar_dot) qbar_dot = -l K (C_theta theta_dot^2, S_theta ...)
            kx[i] = -ml * (a + 2.0 * run_x)
            ky[i] = -ml * (b + 2.0 * run_y)
            run_x += a
            run_y += b
            T[i] = 0.0
        self._transpose(kx, ky, T, W_out)  # eq 30: J^T M script-J ...
        if self.law == 0:  # friction.VISCOUS (a C constant here, not the module's name)
            for i in range(n):
                f_par = c_x[i] * (c[i] * X[i] + s[i] * Y[i])  # eq 12
                f_perp = c_y[i] * (c[i] * Y[i] - s[i] * X[i])
                Fx[i] = c[i] * f_par - s[i] * f_perp  # back to the world frame
                Fy[i] = s[i] * f_par + c[i] * f_perp
                T[i] = c_theta[i] * w[i]  # eq 15
        else:
            for i in range(n):
                # Coulomb (docs/model.md, eq C1): mu p tanh(v / epsilon) along and across
                f_par = c_x[i] * tanh(e * (c[i] * X[i] + s[i] * Y[i]))
                f_perp = c_y[i] * tanh(e * (c[i] * Y[i] - s[i] * X[i]))
                Fx[i] = c[i] * f_par - s[i] * f_perp  # back to the world frame
                Fy[i] = s[i] * f_par + c[i] * f_perp
                T[i] = c_theta[i] * tanh(lr * w[i])  # eq C2: the tip speed l theta_dot
        self._transpose(Fx, Fy, T, C_out)  # eq 14 (its Coulomb counterpart: eq C3)

    @cython.cfunc
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def _base_columns(self) -> cython.void:
        """cols[0..2] = H e_0, H e_1, H e_2: the base columns of H at the current angles."""
        n: cython.Py_ssize_t = self.n
        i: cython.Py_ssize_t
        f: cython.double
        acc_x: cython.double = 0.0
        acc_y: cython.double = 0.0
        # e_0, e_1: every link translates by one along x (y), X = 1 (Y = 1), w = 0 (eq 9), so
        # J^T M J e (eq 32) is one pass from the tail: (K^T m 1)_i = m (2 (n - 1 - i) + 1)
        for i in range(n - 1, -1, -1):
            f = self.m * (2.0 * (n - 1 - i) + 1.0)
            acc_x -= self.l * self.s[i] * f
            acc_y += self.l * self.c[i] * f
            self.cols[0, 2 + i] = acc_x
            self.cols[1, 2 + i] = acc_y
        self.cols[0, 0] = self.cols[1, 1] = n * self.m
        self.cols[0, 1] = self.cols[1, 0] = 0.0
        for i in range(n + 2):
            self.v[i] = 0.0
        self.v[2] = 1.0
        self._inertia_times(self.v, self.cols[2])

    @cython.cfunc
    @cython.cdivision(True)
    def _solve_base(self, rhs0: cython.double, rhs1: cython.double, rhs2: cython.double,
                    w_ddot: cython.double[:]) -> cython.void:
        """w_ddot = -H_11^-1 rhs (eq 48): H_11 = [[M, 0, a], [0, M, b], [a, b, d]]."""
        M: cython.double = self.cols[0, 0]
        a: cython.double = self.cols[0, 2]
        b: cython.double = self.cols[1, 2]
        d: cython.double = self.cols[2, 2]
        z: cython.double = (rhs2 - (a * rhs0 + b * rhs1) / M) / (d - (a * a + b * b) / M)
        w_ddot[2] = -z
        w_ddot[0] = -(rhs0 - a * z) / M
        w_ddot[1] = -(rhs1 - b * z) / M

    @cython.cfunc
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def _computed_torque(self, Hu: cython.double[:], h: cython.double[:],
                         w_ddot: cython.double[:], tau: cython.double[:]) -> cython.void:
        """tau of eq 50, evaluated as eq 44 with w_ddot from eq 48; Hu = H [0, u], h = W + C,
        and the base columns of H in cols."""
        j: cython.Py_ssize_t
        self._solve_base(Hu[0] + h[0], Hu[1] + h[1], Hu[2] + h[2], w_ddot)  # eq 48
        for j in range(self.n - 1):
            tau[j] = (self.cols[0, 3 + j] * w_ddot[0] + self.cols[1, 3 + j] * w_ddot[1]
                      + self.cols[2, 3 + j] * w_ddot[2] + Hu[3 + j] + h[3 + j])  # eq 44

    @cython.ccall
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def closed_loop(self, y: cython.double[:, :], phi_ref: cython.double[:],
                    phi_dot_ref: cython.double[:], phi_ddot_ref: cython.double[:],
                    k_p: cython.double, k_d: cython.double, c_x: cython.double[:, :],
                    c_y: cython.double[:, :], c_theta: cython.double[:, :],
                    dy: cython.double[:, :], tau: cython.double[:, :]) -> cython.void:
        """dy/dt of the states y = [q, q_dot] (one row each) tracking the reference with
        u = phi_ddot_ref + k_d (phi_dot_ref - phi_dot) + k_p (phi_ref - phi) (eqs 50-52), and
        the yaw torques. Row b uses the friction coefficients of row b of c_x, c_y, c_theta."""
        n: cython.Py_ssize_t = self.n
        n2: cython.Py_ssize_t = n + 2
        b: cython.Py_ssize_t
        j: cython.Py_ssize_t
        q: cython.double[:]
        q_dot: cython.double[:]
        for b in range(y.shape[0]):
            q = y[b, :n2]
            q_dot = y[b, n2:2 * n2]
            self._angles(q)
            self._base_columns()
            self.v[0] = 0.0
            self.v[1] = 0.0
            self.v[2] = 0.0
            for j in range(n - 1):
                self.u[j] = (phi_ddot_ref[j] + k_d * (phi_dot_ref[j] - q_dot[3 + j])
                             + k_p * (phi_ref[j] - q[3 + j]))
                self.v[3 + j] = self.u[j]
            self._inertia_times(self.v, self.cols[3])
            self._coriolis_friction(q_dot, c_x[b], c_y[b], c_theta[b], self.h, dy[b, n2:])
            for j in range(n2):
                self.h[j] += dy[b, n2 + j]  # h = W + C
            self._computed_torque(self.cols[3], self.h, dy[b, n2:n2 + 3], tau[b])
            for j in range(n2):
                dy[b, j] = q_dot[j]  # eq 51: d q / dt = q_dot
            for j in range(n - 1):
                dy[b, n2 + 3 + j] = self.u[j]  # eq 52: phi_ddot = u

    @cython.ccall
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def terms(self, q: cython.double[:], q_dot: cython.double[:], c_x: cython.double[:],
              c_y: cython.double[:], c_theta: cython.double[:], H: cython.double[:, :],
              W_vec: cython.double[:], C_vec: cython.double[:]) -> cython.void:
        """H (formed column by column), W_vec and C_vec of eq 32 at one state."""
        i: cython.Py_ssize_t
        k: cython.Py_ssize_t
        self._angles(q)
        for k in range(self.n + 2):
            for i in range(self.n + 2):
                self.v[i] = 0.0
            self.v[k] = 1.0
            self._inertia_times(self.v, self.h)
            for i in range(self.n + 2):
                H[i, k] = self.h[i]
        self._coriolis_friction(q_dot, c_x, c_y, c_theta, W_vec, C_vec)

    @cython.ccall
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def torque_from_matrix(self, H: cython.double[:, :], h: cython.double[:],
                           u: cython.double[:], w_ddot: cython.double[:],
                           tau: cython.double[:]) -> cython.void:
        """Eqs 44, 48, 50 for a given H (formed) and h = W + C."""
        i: cython.Py_ssize_t
        j: cython.Py_ssize_t
        acc: cython.double
        for i in range(self.n + 2):
            for j in range(3):
                self.cols[j, i] = H[i, j]
            acc = 0.0
            for j in range(self.n - 1):
                acc += H[i, 3 + j] * u[j]
            self.v[i] = acc
        self._computed_torque(self.v, h, w_ddot, tau)

    @cython.ccall
    def base_rate_at_rest(self, q: cython.double[:], phi_dot: cython.double[:],
                          w_dot: cython.double[:]) -> cython.void:
        """w_dot with H_11 w_dot + H_12 phi_dot = 0 (zero momenta, sec V.A)."""
        j: cython.Py_ssize_t
        self._angles(q)
        self._base_columns()
        self.v[0] = 0.0
        self.v[1] = 0.0
        self.v[2] = 0.0
        for j in range(self.n - 1):
            self.v[3 + j] = phi_dot[j]
        self._inertia_times(self.v, self.h)
        self._solve_base(self.h[0], self.h[1], self.h[2], w_dot)


_CACHE: dict = {}


def as_buffer(a, dtype=float) -> np.ndarray:
    """``a`` as a C-contiguous, writeable array: what the kernels' typed memoryviews take (a
    read-only array, e.g. one that wraps a message's buffer, is copied)."""
    a = np.ascontiguousarray(a, dtype=dtype)
    return a if a.flags.writeable else a.copy()


def dynamics_of(robot: Robot, law: str = DEFAULT_LAW, epsilon: float = SLIP_SPEED) -> Dynamics:
    """The Dynamics of a robot on a friction law (default: the paper's viscous law; epsilon is
    Coulomb's slip speed), made once per (n, m, l, law, epsilon)."""
    code = LAWS[law]
    eps = epsilon if code == COULOMB else 1.0
    key = (robot.n, robot.m, robot.l, code, eps)
    dyn = _CACHE.get(key)
    if dyn is None:
        dyn = _CACHE[key] = Dynamics(robot, code, eps)
    return dyn


def _rows(a, n: int, batch: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(a, dtype=float), (batch, n)).copy()


def equations_of_motion(q, q_dot, c_x, c_y, c_theta, robot: Robot, law: str = DEFAULT_LAW,
                        epsilon: float = SLIP_SPEED):
    """H, W diag(J q_dot) J q_dot and C q_dot of eq 32: H q_ddot + W_vec + C_vec = E tau (C q_dot
    the friction of ``law``: eq 14, or eq C3 under Coulomb). q, q_dot may be (n+2,) or a stack
    (B, n+2)."""
    q = np.asarray(q, dtype=float)
    single = q.ndim == 1
    q2 = np.atleast_2d(q)
    B, n2 = q2.shape
    qd2 = _rows(q_dot, n2, B)
    cx, cy, ct = (_rows(a, robot.n, B) for a in (c_x, c_y, c_theta))
    H = np.zeros((B, n2, n2))
    W_vec, C_vec = np.zeros((B, n2)), np.zeros((B, n2))
    dyn = dynamics_of(robot, law, epsilon)
    for b in range(B):
        dyn.terms(as_buffer(q2[b]), qd2[b], cx[b], cy[b], ct[b], H[b], W_vec[b],
                  C_vec[b])
    return (H[0], W_vec[0], C_vec[0]) if single else (H, W_vec, C_vec)


def computed_torque(H, W_vec, C_vec, u) -> tuple[np.ndarray, np.ndarray]:
    """Yaw torques tau that give phi_ddot = u exactly, and the resulting base acceleration.

    Returns (tau, w_ddot). tau equals eq 50, tau = calH u + W_2 + C_2 - H_21 H_11^-1 (W_1 + C_1);
    it is evaluated as eq 44 with w_ddot from eq 48, which is the same expression.
    """
    H = np.asarray(H, dtype=float)
    n2 = H.shape[-1]
    dyn = _dynamics_for_size(n2 - 2)
    h = np.asarray(W_vec, dtype=float) + np.asarray(C_vec, dtype=float)
    tau, w_ddot = np.zeros(n2 - 3), np.zeros(3)
    dyn.torque_from_matrix(as_buffer(H), as_buffer(h), as_buffer(u), w_ddot, tau)
    return tau, w_ddot


def _dynamics_for_size(n: int) -> Dynamics:
    return dynamics_of(Robot(n=n))  # torque_from_matrix uses no robot constant but n


def friction_bar(theta, l: float, c_x, c_y, c_theta, qbar_dot, law: str = DEFAULT_LAW,
                 epsilon: float = SLIP_SPEED) -> np.ndarray:
    """Cbar qbar_dot = dR/dqbar_dot (eq 29) of the dissipation function of eqs 12-18 (or the
    Coulomb friction of eq C3), in the link coordinates qbar: the q-space friction of the
    state q = [x_h, y_h, theta_1, phi] with theta = theta(q), pulled back through J_qqbar^-T."""
    theta = np.asarray(theta, dtype=float)
    n = theta.size
    q = np.concatenate((np.zeros(2), [theta[0]], np.diff(theta)))
    qbar_dot = np.asarray(qbar_dot, dtype=float)
    q_dot = np.concatenate((qbar_dot[:2], [qbar_dot[2]], np.diff(qbar_dot[2:])))
    dyn = dynamics_of(Robot(n=n, l=l), law, epsilon)
    W_vec, C_vec = np.zeros(n + 2), np.zeros(n + 2)
    dyn.terms(q, q_dot, *(as_buffer(a) for a in (c_x, c_y, c_theta)),
              np.zeros((n + 2, n + 2)), W_vec, C_vec)
    out = C_vec.copy()  # J_qqbar^T Cbar_vec: undo the running sum over the links
    out[2:-1] -= C_vec[3:]
    return out


def base_velocity_at_rest(q: np.ndarray, phi_dot: np.ndarray, robot: Robot) -> np.ndarray:
    """w_dot that makes the CM velocity and the total angular momentum zero (sec V.A).

    The first three rows of H q_dot are the linear momentum and the angular momentum about the
    head; with zero linear momentum the latter is the angular momentum about any point.
    """
    w_dot = np.zeros(3)
    dynamics_of(robot).base_rate_at_rest(as_buffer(q), as_buffer(phi_dot), w_dot)
    return w_dot


def kinetic_energy(H: np.ndarray, q_dot: np.ndarray) -> float:
    """T of eq 10."""
    return 0.5 * float(q_dot @ H @ q_dot)
