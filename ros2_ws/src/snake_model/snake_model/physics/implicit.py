"""Implicit time-stepping of regularised Coulomb friction: a step whose length is set by
accuracy, not by the stiffness mu p / epsilon of the regularisation (docs/model.md, "Implicit
Coulomb stepping").

The yaw joints are prescribed (computed torque, eqs 50-52 with k_p = k_d = 0: phi_ddot =
phi_ddot_ref exactly), so the stiff friction acts only through the three base rates
w_dot = [x_h_dot, y_h_dot, theta_1_dot] (the first three rows of eq 32, where E tau has no
part). The building block is a backward-Euler step of length h from (q_k, q_dot_k), the
friction taken at the end state as in Moreau's time-stepping (J. J. Moreau, "Unilateral contact
and dry friction in finite freedom dynamics", CISM 302, 1988; M. Jean, "The non-smooth contact
dynamics method", CMAME 177, 1999), inertia and Coriolis terms at the midpoint:

    H_1(q_m) (q_dot_{k+1} - q_dot_k) / h + W_1(q_m, q_dot_k) + C_1(q_{k+1}, q_dot_{k+1}) = 0  (I1)
    E tau_k = H(q_m) (q_dot_{k+1} - q_dot_k) / h + W(q_m, q_dot_k) + C(q_{k+1}, q_dot_{k+1})  (I2)
    q_{k+1} = q_k + h q_dot_{k+1} (base), phi(t_k + h) (joints); q_m = q_k + h/2 q_dot_k      (I3)

with the joints' phi, phi_dot those of the reference at each time. (I1) is three equations in
the three base rates (the end angles turn with theta_1 = theta_1,k + h theta_1_dot): Newton's
method with a line search along the Newton direction. At fixed angles (I1) is the gradient of
the strictly convex (1/2h) |v - v_k|^2_{H_11} + b . v + Phi(v), Phi the friction potential
(sum of mu p epsilon log cosh(slip / epsilon)), which is why a search that stops where the
directional derivative turns non-negative makes progress for any epsilon. The friction values
come from the kernel (dynamics.Dynamics.terms, eq C3); this module adds only their slope (eq C1
differentiated) for Newton's matrix.

Backward Euler is first order. The step is its local Richardson extrapolation (the extrapolated
implicit Euler of Deuflhard's EULEX/SEULEX family; Hairer and Wanner, Solving ODEs II, sec IV.9):

    y_{k+1} = 2 y_{h/2}^{(2)} - y_h      (y = [q, q_dot] and the integrals of eq 41)       (I4)

one step of h and two of h/2; second order where the motion is smooth. Its stability function
R(z) = 2 / (1 - z/2)^2 - 1 / (1 - z) has |R| < 1 on the whole negative axis (friction's modes:
the slopes are symmetric, dissipative) and R -> 0 as z -> -infinity, so a link held inside the
band by a slope mu p / epsilon far beyond 1/h is damped within the step at any epsilon.

SetValuedCoulomb is the same step on the unregularised law (epsilon = 0, eq L1): at fixed angles
(I1) is then the optimality condition of (1/2h) |v - v_k|^2_{H_11} + b . v + sum_j w_j |slip_j|,
solved exactly by an active-set method (l1_qp); the velocity is unique, the forces of stuck
components may not be, and stuck_forces picks them (by default the limit of the tanh law).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snake_model.physics import l1qp
from snake_model.physics.dynamics import Dynamics
from snake_model.physics.kinematics import J_q_qbar, link_angles, link_jacobians
from snake_model.physics.robot import Robot

# The converged setting of the convergence study (docs/model.md, "Implicit Coulomb
# stepping" and "The epsilon -> 0 limit"): every check case's figures (LU, SW, SL) within 1e-3
# of their epsilon -> 0 limit, the set-valued step's (SetValuedCoulomb) at the same h, and
# within 1e-3 of the h -> 0 estimates of the set-valued step run to T/8192-T/16384 (at T/1024
# sinus-lifting's energies were 2.6e-3 below theirs)
CONVERGED_SLIP_SPEED = 1e-8  # [m/s]
CONVERGED_STEPS_PER_PERIOD = 2048
NEWTON_TOL = 1e-9  # Newton stops when no link slip changes by more than this times epsilon
NEWTON_MAX = 300  # Newton iterations per pass at most (the step's cost is bounded a priori;
# at 60, passes that reach plateaus at epsilon 1e-9 stopped short and gave E_yaw outliers)
SEARCH_MAX = 30  # line-search iterations per Newton iteration at most


def slip_map(q: np.ndarray, robot: Robot) -> np.ndarray:
    """G (3n, n+2): the slips of the links as linear maps of q_dot at the angles of q: rows
    0..n-1 along the links (c v_x + s v_y), n..2n-1 across them (c v_y - s v_x), 2n..3n-1 the
    tip speeds l theta_dot (eqs 9, 31; the slips of eq C1 and C2)."""
    n, l = robot.n, robot.l
    theta = link_angles(q[2], q[3:n + 2])
    J_x, J_y = link_jacobians(theta, l)  # (n, n+2) in qbar (eq 9)
    Jq = J_q_qbar(n)
    s, c = np.sin(theta)[:, None], np.cos(theta)[:, None]
    return np.vstack(((c * J_x + s * J_y) @ Jq, (c * J_y - s * J_x) @ Jq, l * Jq[2:]))


def _slope(slip: np.ndarray, epsilon: float) -> np.ndarray:
    """d tanh(s / epsilon) / ds = sech^2(s / epsilon) / epsilon (eq C1 differentiated)."""
    x = np.minimum(np.abs(slip) / epsilon, 300.0)
    return 1.0 / (epsilon * np.cosh(x) ** 2)


def extrapolated_integral(values: np.ndarray, h: float) -> np.ndarray:
    """Integral over the steps of a quantity known at the midpoints of each step's three
    backward-Euler substeps, values (steps, 3, ...) in ImplicitCoulomb.step's order (the step
    of h, then its halves): the midpoint rule on each, combined as the states are (eq I4),
    2 (h/2) (v_a + v_b) - h v_h."""
    return h * (values[:, 1] + values[:, 2] - values[:, 0]).sum(axis=0)


@dataclass
class NewtonStats:
    """Newton's work over a run: steps taken, iterations, and passes that hit NEWTON_MAX."""

    steps: int = 0
    iterations: int = 0
    unconverged: int = 0


class ImplicitCoulomb:
    """Steps (I1)-(I2) for one robot on the regularised Coulomb law of slip speed epsilon.
    ``dyn`` is that law's kernel (dynamics.dynamics_of(robot, "coulomb", epsilon))."""

    def __init__(self, dyn: Dynamics, robot: Robot, epsilon: float) -> None:
        n2 = robot.n + 2
        self.dyn, self.robot, self.epsilon = dyn, robot, float(epsilon)
        self.H = np.zeros((n2, n2))
        self._H = np.zeros((n2, n2))
        self._W = np.zeros(n2)
        self._C = np.zeros(n2)
        self.stats = NewtonStats()

    def _terms(self, q, q_dot, cx, cy, ct) -> tuple[np.ndarray, np.ndarray]:
        """W_vec and C_vec of eq 32 at (q, q_dot) (copies), from the kernel."""
        self.dyn.terms(q, q_dot, cx, cy, ct, self._H, self._W, self._C)
        return self._W.copy(), self._C.copy()

    def step(self, q: np.ndarray, q_dot: np.ndarray, h: float, phi: np.ndarray,
             phi_dot: np.ndarray, cx: np.ndarray, cy: np.ndarray, ct: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One extrapolated step of length h from q, q_dot (n+2,): a backward-Euler step (I1)
        of h and two of h/2, combined as 2 y_{h/2} - y_h (eq I4). The joints are given at
        t + h/4, h/2, 3h/4, h (phi: (4, n-1)) and their rates at t + h/2, h (phi_dot: (2,
        n-1)); the friction coefficients at the three substeps' midpoints t + h/2, h/4, 3h/4
        (cx, cy, ct: (3, n), friction.coulomb_coefficients). Returns (q_{k+1}, q_dot_{k+1},
        tau (3, n-1)): the mean yaw torques of the step of h and of the two half steps, in
        that order (the energies are extrapolated as the states are: eq I4 on their
        integrals)."""
        q_h, v_h, tau_h = self.euler_step(q, q_dot, h, phi[1], phi[3], phi_dot[1],
                                          cx[0], cy[0], ct[0])
        q_a, v_a, tau_a = self.euler_step(q, q_dot, 0.5 * h, phi[0], phi[1], phi_dot[0],
                                          cx[1], cy[1], ct[1], 0.5 * (q_dot[:3] + v_h[:3]))
        q_b, v_b, tau_b = self.euler_step(q_a, v_a, 0.5 * h, phi[2], phi[3], phi_dot[1],
                                          cx[2], cy[2], ct[2], v_h[:3])
        self.stats.steps += 1
        return 2.0 * q_b - q_h, 2.0 * v_b - v_h, np.stack((tau_h, tau_a, tau_b))  # eq I4

    def _start(self, q, q_dot, h, phi_mid, phi_dot_end, cx, cy, ct, guess):
        """H, W (eq I1: at q_m = q_k + h/2 q_dot_k and q_dot_k) and the first iterate v
        (n+2,): the joints' end rates phi_dot_end, the base rates ``guess`` or q_dot_k's."""
        q_m = np.empty(q.size)
        q_m[:3] = q[:3] + 0.5 * h * q_dot[:3]
        q_m[3:] = phi_mid
        self.dyn.terms(q_m, q_dot, cx, cy, ct, self.H, self._W, self._C)
        v = q_dot.copy()
        v[3:] = phi_dot_end
        if guess is not None:
            v[:3] = guess
        return self.H.copy(), self._W.copy(), v

    def euler_step(self, q: np.ndarray, q_dot: np.ndarray, h: float, phi_mid: np.ndarray,
                   phi_end: np.ndarray, phi_dot_end: np.ndarray, cx: np.ndarray,
                   cy: np.ndarray, ct: np.ndarray, guess: np.ndarray | None = None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One backward-Euler step (I1)-(I3) of length h from q, q_dot (n+2,): the joints at
        the midpoint and at the end given (phi_mid, phi_end, phi_dot_end: (n-1,)), the
        friction coefficients of the midpoint (cx, cy, ct: (n,)); Newton starts from the base
        rates ``guess`` (3,), default q_dot's. Returns (q_{k+1}, q_dot_{k+1}, tau (n-1,)), tau
        the step's mean yaw torque (eq I2)."""
        H, W, v = self._start(q, q_dot, h, phi_mid, phi_dot_end, cx, cy, ct, guess)
        q_e = np.empty(q.size)  # eq I3: the end configuration, a function of the base rates
        q_e[3:] = phi_end
        v = self._solve(H, q, q_e, q_dot, v, W, h, cx, cy, ct)
        q_e[:3] = q[:3] + h * v[:3]
        _, C = self._terms(q_e, v, cx, cy, ct)
        tau = (H[3:] @ (v - q_dot)) / h + W[3:] + C[3:]  # eq I2
        return q_e, v, tau

    def _solve(self, H, q, q_e, q_dot, v, W, h, cx, cy, ct) -> np.ndarray:
        """The base rates v[:3] that solve (I1): Newton from v, its matrix H_11 / h + G^T D G
        (D the slopes of eq C1) plus the turn of the end configuration with theta_1 (by a
        difference over a turn that moves no slip by more than 1e-3 epsilon), and a line search
        that halves the step until the directional derivative of (I1) along it is no longer
        positive (the step then lowers the convex part of the objective)."""
        eps, l = self.epsilon, self.robot.l
        fixed = (H[:3, 3:] @ (v[3:] - q_dot[3:])) / h + W[:3] - (H[:3, :3] @ q_dot[:3]) / h
        H11 = H[:3, :3] / h
        weight = np.concatenate((cx, cy, ct / l))  # generalised slope per slip (eqs C1, C2)
        tol = max(NEWTON_TOL * eps, 1e-15)  # the floor: rounding of slips near 1 m/s
        turn = 1e-3 * eps  # [rad]: slips move by at most |v| turn with |v| < 1 m/s

        def friction(x: np.ndarray, dtheta: float = 0.0) -> np.ndarray:
            q_e[:3] = q[:3] + h * x[:3]
            q_e[2] += dtheta
            return self._terms(q_e, x, cx, cy, ct)[1][:3]

        def residual(x: np.ndarray) -> np.ndarray:
            return H11 @ x[:3] + fixed + friction(x)  # eq I1

        r = residual(v)
        for _ in range(NEWTON_MAX):
            self.stats.iterations += 1
            C1 = r - H11 @ v[:3] - fixed
            dC = (friction(v, turn) - C1) / turn  # d C_1 / d theta_1 at fixed rates
            q_e[:3] = q[:3] + h * v[:3]
            G = slip_map(q_e, self.robot)  # at the end configuration of the iterate
            Gb = G[:, :3]
            D = weight * _slope(G @ v, eps)
            K = H11 + Gb.T @ (D[:, None] * Gb)
            K[:, 2] += h * dC
            d = -np.linalg.solve(K, r)
            trial = v.copy()
            if float(np.max(np.abs(Gb @ d))) <= tol:  # converged: no slip moves by tol
                trial[:3] += d
                return trial
            g0 = float(d @ r)
            a = 1.0
            for _ in range(SEARCH_MAX):
                trial[:3] = v[:3] + a * d
                r1 = residual(trial)
                g1 = float(d @ r1)
                if g1 <= 0.0 or abs(g1) <= 0.1 * abs(g0):
                    break
                a *= 0.5
            v, r = trial, r1
        self.stats.unconverged += 1
        return v


# ------------------------------------------------------------- the epsilon = 0 limit (eq L1)

STUCK_SLIP = 1e-9  # [m/s]: a component whose limit slip is below this is stuck
PERTURB = 1e-11  # [m/s]: l1_qp's perturbation of the slips (above rounding, below STUCK_SLIP)
ACTIVE_MAX = 200  # active-set iterations per convex solve at most
TURN_MAX = 30  # fixed-point passes over the end angles at most


@dataclass
class LimitStats:
    """The set-valued step's work: solves, active-set iterations, solves whose stuck
    components carry forces the base equations leave undetermined (more stuck components than
    the rank of their slip rows), and solves without a certificate of optimality."""

    steps: int = 0
    iterations: int = 0
    indeterminate: int = 0
    uncertified: int = 0


def l1_qp(A: np.ndarray, b: np.ndarray, g: np.ndarray, a: np.ndarray, w: np.ndarray,
          x0: np.ndarray, start: list[int] | None = None) -> tuple[np.ndarray, int, list[int]]:
    """The minimiser of 1/2 x.A x + b.x + sum_j w_j |g_j.x + a_j| (A SPD, x in R^d, d <= 3;
    eq L1's problem at fixed angles; the compiled kernel physics/l1qp.py) by a primal
    active-set method from x0: on a face (the components
    of the working set S held at zero slip, the others' signs fixed) minimise the quadratic,
    stop at the first kink crossed (its component joins S), and at a face's minimiser release
    the component of S whose multiplier exceeds its bound w_j (it slips the multiplier's way:
    the directional derivative (w_j - mu_j sgn(g_j.d)) |g_j.d| is then negative). The slips
    are perturbed by PERTURB (a fixed pattern), so that no more than d kinks meet at a point
    (structural ties, as the collinear links of sinus-lifting, would otherwise cycle); the
    method is then finite; its last face is then solved unperturbed. ``start``: a first working
    set (the last pass's, over the end angles). Returns (x, iterations, ACTIVE_MAX where it did
    not finish; the final working set)."""
    d = len(x0)  # the kernel solves three unknowns: fewer are padded with free, uncoupled ones
    A3, b3, g3, x = np.eye(3), np.zeros(3), np.zeros((len(a), 3)), np.zeros(3)
    A3[:d, :d], b3[:d], g3[:, :d], x[:d] = A, b, g, x0
    S = np.full(3, -1, dtype=np.intp)
    k0 = len(start or [])
    S[:k0] = start or []
    it = l1qp.solve(A3, b3, g3, np.ascontiguousarray(a, dtype=float),
                    np.ascontiguousarray(w, dtype=float), x, S, k0, PERTURB, ACTIVE_MAX)
    return x[:d], int(it), [int(j) for j in S if j >= 0]


def stuck_forces(g_Z: np.ndarray, w_Z: np.ndarray, r: np.ndarray,
                 selection: str = "regularised") -> np.ndarray:
    """Forces lambda_Z (|lambda_j| <= w_j) of the stuck components with g_Z^T lambda_Z = r.
    Where the stuck rows have full column rank and |Z| = rank the solution is unique; else a
    selection: ``regularised``, the epsilon -> 0 limit of the tanh law (lambda_j =
    w_j tanh(g_j.delta), delta the minimiser of sum w_j log cosh(g_j.delta) - r.delta: the
    stuck slips are epsilon g_j.delta in the regularised step), or ``min-norm``, the least
    sum (lambda_j / w_j)^2."""
    if g_Z.shape[0] == 0:
        return np.zeros(0)
    if selection == "min-norm":
        Wm = w_Z**2
        M = (g_Z.T * Wm) @ g_Z
        lam = Wm * (g_Z @ np.linalg.lstsq(M, r, rcond=None)[0])
        if np.all(np.abs(lam) <= w_Z * (1 + 1e-9)):
            return lam
    delta = np.zeros(g_Z.shape[1])
    for _ in range(100):
        u = np.clip(g_Z @ delta, -30.0, 30.0)
        lam = w_Z * np.tanh(u)
        grad = g_Z.T @ lam - r
        Hs = (g_Z.T * (w_Z / np.cosh(u) ** 2)) @ g_Z
        step = -np.linalg.lstsq(Hs + 1e-14 * np.trace(Hs) * np.eye(Hs.shape[0]), grad,
                                rcond=None)[0]

        def psi(dl):
            uu = g_Z @ dl
            return float(np.sum(w_Z * (np.abs(uu) + np.log1p(np.exp(-2 * np.abs(uu))))
                                ) - float(r @ dl))

        f0, a = psi(delta), 1.0
        while a > 1e-12 and psi(delta + a * step) > f0 - 1e-4 * a * float(step @ -grad):
            a *= 0.5
        delta = delta + a * step
        if float(np.max(np.abs(grad))) <= 1e-13 * max(1.0, float(np.max(np.abs(r)))):
            break
    return w_Z * np.tanh(np.clip(g_Z @ delta, -30.0, 30.0))


class SetValuedCoulomb(ImplicitCoulomb):
    """The step (I1)-(I4) on the set-valued Coulomb law itself (epsilon = 0, docs/model.md
    "The epsilon -> 0 limit"): at fixed angles (I1) is the stationarity condition of

        (1/2h) |v - v_k|^2_{H_11} + b . v + sum_j w_j |g_j . v + a_j|                    (L1)

    (w = mu p along, across, mu_theta p / l in rotation; g_j . v + a_j the slips of eq C1/C2
    through the slip map G, a_j the joints' part), the friction potential's epsilon -> 0
    limit, strictly convex, so v is unique; l1_qp solves it exactly, and a fixed point over
    the end angles (G at theta_1,k + h theta_1_dot) closes (I1). The forces are those of the
    slipping components, -w sgn(slip), and on the stuck ones (zero slip) any that balance
    (I1): ``stuck_forces`` picks them (``selection``) where the base equations leave them
    undetermined. The yaw torques follow from (I2) with those forces."""

    def __init__(self, dyn: Dynamics, robot: Robot, selection: str = "regularised") -> None:
        super().__init__(dyn, robot, 1.0)
        self.selection = selection
        self.limit = LimitStats()

    def euler_step(self, q, q_dot, h, phi_mid, phi_end, phi_dot_end, cx, cy, ct, guess=None):
        n2 = q.size
        H, W, v = self._start(q, q_dot, h, phi_mid, phi_dot_end, cx, cy, ct, guess)
        A = H[:3, :3] / h
        b = (H[:3, 3:] @ (v[3:] - q_dot[3:])) / h + W[:3] - A @ q_dot[:3]
        w = np.concatenate((cx, cy, ct / self.robot.l))  # eq L1's weights
        on = w > 0.0
        q_e = np.empty(n2)
        q_e[3:] = phi_end
        stuck: list[int] = []
        for _ in range(TURN_MAX):
            q_e[:3] = q[:3] + h * v[:3]
            G = slip_map(q_e, self.robot)[on]
            x, it, stuck = l1_qp(A, b, G[:, :3], G[:, 3:] @ v[3:], w[on], v[:3], stuck)
            self.limit.iterations += it
            moved = float(np.max(np.abs(x - v[:3])))
            v[:3] = x
            if moved <= 1e-13 * (1.0 + float(np.max(np.abs(x)))):  # [m/s, rad/s]
                break
        q_e[:3] = q[:3] + h * v[:3]
        G = slip_map(q_e, self.robot)[on]
        lam = self._forces(A, b, G, v, w[on])
        C = G.T @ lam  # eq C3 with the limit's forces
        tau = (H[3:] @ (v - q_dot)) / h + W[3:] + C[3:]  # eq I2
        self.limit.steps += 1
        return q_e, v, tau

    def _forces(self, A, b, G, v, w) -> np.ndarray:
        """The link forces of the limit at the solved v: w sgn(slip) where it slips (on the
        left of (I1)), on the stuck components the balance's unique solution or, where it has
        many, the selection; a solve whose stuck forces do not balance (I1) within their
        bounds counts as uncertified."""
        s = G @ v
        Z = np.abs(s) <= STUCK_SLIP
        lam = w * np.sign(s)
        lam[Z] = 0.0
        r = -(A @ v[:3] + b + G[:, :3].T @ lam)  # what the stuck forces must supply
        gZ = G[Z, :3]
        rank = np.linalg.matrix_rank(gZ) if gZ.size else 0
        self.undetermined = int(Z.sum()) - rank  # the dimension of the stuck forces' set
        if self.undetermined > 0:
            self.limit.indeterminate += 1
        if self.undetermined == 0 and gZ.size:  # unique: the balance alone gives them
            lam[Z] = np.linalg.lstsq(gZ.T, r, rcond=None)[0]
        else:
            lam[Z] = stuck_forces(gZ, w[Z], r, self.selection)
        resid = float(np.max(np.abs(gZ.T @ lam[Z] - r))) if gZ.size else float(
            np.max(np.abs(r)))
        inside = bool(np.all(np.abs(lam[Z]) <= w[Z] * (1.0 + 1e-6)))  # within the cone
        if resid > 1e-9 * max(1.0, float(np.max(np.abs(A @ v[:3])))) or not inside:
            self.limit.uncertified += 1
        return lam
