"""Vertical quasi-static equilibrium of a snake robot (paper Sec. III.C, eqs 33-40).

n links (link 1 is the head), joint i joins links i and i+1 (arrays below are 0-based).
Unknowns: roll constraint torques n_roll (n-1), pitch torques tau_hat (n-1), vertical joint
forces f (n-1), normal forces p (n; p_i = 0 on lifted links). Among the solutions of (34)-(36)
with p >= 0 the one of minimum ||tau_hat||^2 is returned. It is unique: the objective is
strictly convex in tau_hat over a convex feasible set, so the optimal tau_hat is unique; and
once tau_hat is fixed, rows 1..n-1 of (36), (35) and then (34) solve forward for n_roll, f and
p (n_1 = sin(phi_1) tau_1, n_i = cos(phi_{i-1}) n_{i-1} + ...; f_1 = ..., f_i = ... - f_{i-1};
p = m g e - D f), e.g. tau_hat = 0 forces n_roll = 0, f = 0, p = m g e. Hence
(n_roll, f, p) = (N tau, F tau, m g e - K tau) and the problem reduces to the minimum-norm
tau with N[-1] tau = 0 (last row of 36), the last row of (35), K_k tau = m g on lifted links
and K_k tau <= m g on grounded ones. solve(): (1) exact KKT solve with the last active set,
accepted only if KKT holds; (2) else active set / infeasibility from an exact least-distance
NNLS (Lawson-Hanson), then KKT; (3) only if that cannot certify, OSQP on the full variables
(fixed sparsity) guides the active set. OSQP alone was seen to flag feasible shapes infeasible.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from snake_model.physics.dynamics import as_buffer
from snake_model.physics.statics_chain import residual, walk
from snake_model.physics.statics_kkt import ChainEquilibrium, active_step
from snake_model.physics.statics_osqp import CM_REASON, OsqpEquilibrium

# The common case runs compiled, O(n) a solve (statics_kkt.py, statics_chain.py); the rare
# paths (SVD, LDP, OSQP) form the reduced matrices, O(n^2), and import scipy and OSQP there.

_HALF_PI = 0.5 * np.pi
DEGENERATE_STEP = 1e-7  # relative shape step off an isolated degenerate shape


@dataclass(frozen=True, eq=False)
class Equilibrium:
    """Result of the vertical equilibrium solve (arrays NaN-filled when infeasible)."""

    status: str  # "solved" or "infeasible"
    p: np.ndarray  # (n,) normal forces, 0 for lifted links
    tau_hat: np.ndarray  # (n-1,) pitch joint torques
    n_roll: np.ndarray  # (n-1,) roll constraint torques
    f: np.ndarray  # (n-1,) vertical joint constraint forces
    reason: str = ""  # why infeasible
    degenerate: bool = False  # the equations lost rank at this shape (e.g. collinear supports)

    @property
    def solved(self) -> bool:
        """True when an equilibrium was found."""
        return self.status == "solved"


def _check_range(phi: np.ndarray) -> None:
    """Every joint angle (of one shape or of many) finite and in (-pi/2, pi/2)."""
    if not np.all(np.isfinite(phi)) or np.any(np.abs(phi) >= _HALF_PI):
        raise ValueError("phi must be finite with every |phi_i| < pi/2 (range (-pi/2, pi/2))")


def _check_inputs(phi, grounded, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    phi = np.asarray(phi, dtype=float)
    if phi.ndim != 1 or phi.size < 3 or (n is not None and phi.shape != (n - 1,)):
        want = f"({n - 1},)" if n is not None else "(n-1,) with n >= 4"
        raise ValueError(f"phi must have shape {want}, got {phi.shape}")
    _check_range(phi)
    grounded = np.asarray(grounded)
    if grounded.dtype != np.bool_ or grounded.shape != (phi.size + 1,):
        raise ValueError(
            f"grounded must be a bool array of shape ({phi.size + 1},), "
            f"got {grounded.dtype} {grounded.shape}"
        )
    return as_buffer(phi), as_buffer(grounded, bool)  # the kernels take writeable buffers


def equilibrium_matrices(phi: np.ndarray, l: float) -> tuple[np.ndarray, ...]:
    """Return D, D_c, D_bar_c, A, S_bar, S_tilde (eqs 34-40), each n x (n-1).

    ``l`` is accepted for API symmetry; A is returned unscaled (eq 35 uses l*A).
    """
    phi = np.asarray(phi, dtype=float)
    n, j = phi.size + 1, np.arange(phi.size)
    c, s = np.cos(phi), np.sin(phi)
    D, D_c, D_bar_c, A, S_bar, S_tilde = (np.zeros((n, n - 1)) for _ in range(6))
    D_c[j, j], D_c[j + 1, j] = c, -1.0  # eq 37
    D[j, j], D[j + 1, j] = 1.0, -1.0  # D = D_c at phi = 0
    A[j, j], A[j + 1, j] = 1.0, 1.0  # A = -D_c at phi = pi
    D_bar_c[j, j], D_bar_c[j + 1, j] = 1.0, -c  # eq 38
    S_bar[j, j] = s  # eq 39
    S_tilde[j + 1, j] = s  # eq 40
    return D, D_c, D_bar_c, A, S_bar, S_tilde


def _residual(c, s, grounded, n_roll, tau, f, p, mg: float, l: float) -> float:
    """Max abs residual of the per-link equations (33) (== 34-36) and p = 0 when lifted."""
    c, s, n_roll, tau, f, p = (as_buffer(a) for a in (c, s, n_roll, tau, f, p))
    return residual(c, s, as_buffer(grounded, np.uint8), n_roll, tau, f, p, float(mg),
                    float(l))


def equilibrium_residual(phi, grounded, sol_or_arrays, m: float, l: float, g: float) -> float:
    """Max abs residual of eqs 34-36 and of p_i = 0 on lifted links.

    ``sol_or_arrays`` is an Equilibrium or a tuple (p, tau_hat, n_roll, f).
    """
    phi, grounded = _check_inputs(phi, grounded)
    if isinstance(sol_or_arrays, Equilibrium):
        s = sol_or_arrays
        p, tau, n_roll, f = s.p, s.tau_hat, s.n_roll, s.f
    else:
        p, tau, n_roll, f = (np.asarray(a, dtype=float) for a in sol_or_arrays)
    return _residual(np.cos(phi), np.sin(phi), grounded, n_roll, tau, f, p, m * g, l)


class EquilibriumSolver:
    """Minimum-||tau_hat|| equilibrium for one link count; keeps a warm OSQP problem."""

    def __init__(self, n: int, m: float, l: float, g: float = 9.81) -> None:
        if int(n) != n or n < 4:
            raise ValueError(f"n must be an integer >= 4, got {n}")
        if not (m > 0 and l > 0 and g > 0):
            raise ValueError(f"m, l, g must be positive, got m={m}, l={l}, g={g}")
        n = int(n)
        self.n, self.m, self.l, self.g = n, float(m), float(l), float(g)
        self.mg = self.m * self.g
        self._tol_p = 1e-12 * max(1.0, n * self.mg)
        self._tol_res = 1e-9 * max(1.0, n * self.mg / 1e3)
        self._active = np.zeros(n, dtype=bool)  # grounded links with p = 0 last time
        self._fast = ChainEquilibrium(n, self.l, self.mg, self._tol_p, self._tol_res)
        self._mats: tuple[np.ndarray, ...] | None = None  # N, F, K, tail of the last _reduce
        self._mask: np.ndarray | None = None  # the mask of the last solve_path
        self._qp: OsqpEquilibrium | None = None  # the OSQP fallback, set up on first use

    def _fast_result(self) -> Equilibrium:
        a = self._fast.arrays
        return Equilibrium("solved", np.maximum(a["p"], 0.0), a["tau"].copy(),
                           a["n_roll"].copy(), a["f"].copy())

    def _reduce(self, phi: np.ndarray) -> None:
        """The shape's cos, sin and row norms (in _fast); the matrices on demand."""
        self._fast.reduce(phi)
        self._mats = None

    def _matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """N, F, K and the two tail rows of the shape of the last _reduce: n_roll = N tau,
        f = F tau, p = m g e - K tau, the tail link's rows c and b (eqs 34-40 reduced), as
        eq 33 walked for each unit tau (ChainEquilibrium.matrices). O(n^2): for the rare
        paths only."""
        if self._mats is None:
            k = self.n - 1
            self._mats = tuple(np.empty(shape) for shape in ((k, k), (k, k), (self.n, k), (2, k)))
            self._fast.matrices(*self._mats)
        return self._mats

    def _min_norm(self, C: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Minimum-norm tau with C tau = d, and nu with tau = C^T nu, by SVD: for the systems
        ChainEquilibrium.kkt hands back, rank-deficient (a degenerate shape) or with more
        rows than columns (least squares)."""
        self._rank_deficient = C.shape[0] <= C.shape[1]
        U, sv, Vt = np.linalg.svd(C, full_matrices=False)
        r = int(np.sum(sv > sv[0] * 1e-11)) if sv.size and sv[0] > 0 else 0
        w = (U[:, :r].T @ d) / sv[:r]
        return Vt[:r].T @ w, U[:, :r] @ (w / sv[:r])

    def _kkt(self, c, s, grounded, active):
        """Exact equality-constrained QP for the zero-force set ~grounded | active."""
        fast = self._fast
        if fast.kkt(grounded.view(np.uint8), active.view(np.uint8)):
            return (self._fast_result(), fast.ok_r, fast.ok_p, fast.ok_d, fast.worst_p,
                    fast.worst_d)
        zero = ~grounded | active
        E = np.flatnonzero(zero)
        N, F, K, tail = self._matrices()
        tail = tail[np.abs(tail).max(axis=1) > 0]  # roll row vanishes at phi = 0
        C = np.vstack((tail, K[E]))
        d = np.concatenate((np.zeros(tail.shape[0]), np.full(E.size, self.mg)))
        norms = np.linalg.norm(C, axis=1)
        norms[norms == 0] = 1.0
        C, d = C / norms[:, None], d / norms
        tau, nu = self._min_norm(C, d)
        p = self.mg - K @ tau
        p_free = np.where(zero, np.inf, p)
        p[zero] = 0.0
        n_roll, f = N @ tau, F @ tau
        res = _residual(c, s, grounded, n_roll, tau, f, p, self.mg, self.l)
        ok_r = res <= self._tol_res
        # multiplier of p_k >= 0 (active grounded k) is -nu_k / norm_k: must be >= 0
        nu_g = np.where(grounded[E], nu[tail.shape[0]:], -np.inf)
        ok_p = p_free.min() >= -self._tol_p
        ok_d = nu_g.size == 0 or nu_g.max() <= 1e-9 * max(1.0, np.abs(nu).max())
        out = Equilibrium("solved", np.maximum(p, 0.0), tau, n_roll, f,
                          degenerate=self._rank_deficient)
        worst_p = int(np.argmin(p_free))
        worst_d = int(E[np.argmax(nu_g)]) if nu_g.size else -1
        return out, ok_r, ok_p, ok_d, worst_p, worst_d

    def _infeasible(self, reason: str) -> Equilibrium:
        k = self.n - 1
        nan = np.full(k, np.nan)
        return Equilibrium("infeasible", np.full(self.n, np.nan), nan, nan.copy(), nan.copy(),
                           reason)

    def _refine(self, c, s, grounded, active) -> Equilibrium | None:
        """Active-set steps from a guess; None when KKT cannot be met in a few steps. The first
        step keeps the guess: the last active set usually still holds along a motion. The
        steps run compiled (ChainEquilibrium.refine) until one needs the SVD; then here."""
        active = active & grounded
        steps = max(8, self.n)  # each step changes one link; KKT stops it
        code = self._fast.refine(grounded.view(np.uint8), active.view(np.uint8), steps)
        if code == 1:
            self._active = active
            return self._fast_result()
        if code == 0:
            return None
        for _ in range(steps):
            out, ok_r, ok_p, ok_d, wp, wd = self._kkt(c, s, grounded, active)
            if ok_r and ok_p and ok_d:
                self._active = active
                return out
            if not active_step(active.view(np.uint8), ok_r, ok_p, ok_d, wp, wd):
                return None
        return None

    def solve(
        self, phi: np.ndarray, grounded: np.ndarray, phi_dot: np.ndarray | None = None
    ) -> Equilibrium:
        """Minimum-||tau_hat||^2 solution of eqs 34-36 with p >= 0, p = 0 on lifted links.

        At an isolated degenerate shape (the equations lose rank, e.g. supports exactly
        collinear at a symmetric instant) the minimum-norm torques jump to another branch for
        that instant only. Given the joint rates ``phi_dot``, such a shape is solved a moment
        later along the motion (a phase step of DEGENERATE_STEP), so the torques stay on the
        branch they follow before and after.
        """
        eq = self._solve(phi, grounded)
        if eq.degenerate and phi_dot is not None:
            rate = float(np.max(np.abs(phi_dot)))
            if rate > 0.0:
                dt = DEGENERATE_STEP * float(np.max(np.abs(phi))) / rate
                later = self._solve(np.asarray(phi) + dt * np.asarray(phi_dot), grounded)
                if later.solved:
                    return later
        return eq

    def solve_path(self, phi: np.ndarray, grounded: np.ndarray, phi_dot: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """solve() for the shapes along a motion, phi and phi_dot (S, n-1), under one mask.

        Returns p (S, n), tau_hat (S, n-1) and solved (S,); rows that are not solved hold NaN.
        Each row is the solve() of that row, in order (the active set carries over).
        """
        phi = as_buffer(phi)
        S = phi.shape[0]
        p, tau_hat = np.full((S, self.n), np.nan), np.full((S, self.n - 1), np.nan)
        solved = np.zeros(S, dtype=bool)
        if S:
            _check_inputs(phi[0], grounded, self.n)  # shapes and mask
            _check_range(phi)
        grounded = as_buffer(grounded, bool)
        g8 = grounded.view(np.uint8)
        self._mats = None  # the compiled rows reduce shapes of their own
        if self._mask is not None and not np.array_equal(grounded, self._mask):
            self._active = _shifted(self._active, self._mask, grounded)
        self._mask = grounded.copy()
        enough = np.count_nonzero(grounded) >= 3
        steps = max(8, self.n)  # each step changes one link; KKT stops it
        i = 0
        while i < S:
            if enough:  # compiled rows, up to one that needs the rare paths
                done = self._fast.solve_path(phi[i:], g8, self._active.view(np.uint8), steps,
                                             p[i:], tau_hat[i:])
                solved[i:i + done] = True
                i += done
                if i == S:
                    break
            eq = self.solve(phi[i], grounded, phi_dot[i])
            if eq.solved:
                p[i], tau_hat[i], solved[i] = eq.p, eq.tau_hat, True
            i += 1
        return p, tau_hat, solved

    def _solve(self, phi: np.ndarray, grounded: np.ndarray) -> Equilibrium:
        phi, grounded = _check_inputs(phi, grounded, self.n)
        n_g = int(np.count_nonzero(grounded))
        if n_g < 3:
            return self._infeasible(f"fewer than 3 grounded links (n_g={n_g})")
        self._reduce(phi)
        c, s = self._fast.arrays["c"], self._fast.arrays["s"]
        for start in (self._active.copy(), np.zeros(self.n, dtype=bool)):
            out = self._refine(c, s, grounded, start)  # active-set steps from the last set, or
            if out is not None:  # from none; KKT holds at what they return: the optimum
                return out
        guess = self._ldp(grounded)
        if isinstance(guess, str):
            return self._infeasible(guess)
        out = self._refine(c, s, grounded, guess)
        return out if out is not None else self._osqp(phi, grounded, c, s)

    def _ldp(self, grounded: np.ndarray) -> np.ndarray | str:
        """Exact active set (or infeasibility) by least-distance programming via NNLS.

        Equalities (tail rows, p = 0 on lifted links) give tau = tau0 + Z y with Z orthonormal
        and tau0 _|_ Z, so min ||tau|| is min ||y|| s.t. G y >= h (p >= 0 on grounded links),
        solved as NNLS (Lawson & Hanson, ch. 23); a zero NNLS residual is a Farkas certificate.
        """
        lifted = np.flatnonzero(~grounded)
        _, _, K, tail = self._matrices()
        C = np.vstack((tail, K[lifted]))
        d = np.concatenate((np.zeros(2), np.full(lifted.size, self.mg)))
        norms = np.linalg.norm(C, axis=1)
        norms[norms < 1e-300] = 1.0
        C, d = C / norms[:, None], d / norms
        U, sv, Vt = np.linalg.svd(C, full_matrices=True)
        r = int(np.sum(sv > sv[0] * 1e-11)) if sv[0] > 0 else 0
        tau0 = Vt[:r].T @ ((U[:, :r].T @ d) / sv[:r])
        if np.abs(C @ tau0 - d).max() > 1e-9 * max(1.0, np.abs(d).max()):
            return "equations (34)-(36) have no solution for this shape and lifted set"
        KG = K[grounded]
        G = -KG @ Vt[r:].T  # p >= 0  <=>  G y >= h
        h = KG @ tau0 - self.mg
        scale = np.linalg.norm(KG, axis=1) * self.mg * self.l
        E = np.vstack((G.T, h[None, :])) / scale
        rhs = np.zeros(E.shape[0])
        rhs[-1] = 1.0
        from scipy.optimize import nnls

        u, rnorm = nnls(E, rhs)
        if rnorm < 1e-9:  # E u = e_last, u >= 0: no tau with p >= 0
            return CM_REASON
        active = np.zeros(self.n, dtype=bool)
        active[np.flatnonzero(grounded)[u > 0]] = True
        return active

    def _osqp(self, phi, grounded, c, s) -> Equilibrium:
        """Fallback: OSQP on the full variables guides the active set, then exact KKT."""
        if self._qp is None:
            self._qp = OsqpEquilibrium(self.n, self.l, self.mg)
        for guess in self._qp.guesses(phi, grounded):
            if isinstance(guess, str):
                return self._infeasible(guess)
            out = self._refine(c, s, grounded, guess)
            if out is not None:
                return out
        raise AssertionError("OsqpEquilibrium.guesses ends with a reason")  # pragma: no cover


def _shifted(active: np.ndarray, old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """A guess of the active set under a new mask: the serpenoid's pattern travels along the
    body, so where the new mask is the old one moved a link (towards the tail or the head)
    more closely than it is the old one, the active set moves with it."""
    out = np.zeros_like(active)
    stay = np.count_nonzero(old != new)
    tail = np.count_nonzero(old[:-1] != new[1:]) + int(new[0])
    head = np.count_nonzero(old[1:] != new[:-1]) + int(new[-1])
    if tail < min(stay, head):
        out[1:] = active[:-1]
    elif head < stay:
        out[:-1] = active[1:]
    else:
        out[:] = active
    return out & new


@lru_cache(maxsize=64)
def _cached_solver(n: int, m: float, l: float, g: float) -> EquilibriumSolver:
    return EquilibriumSolver(n, m, l, g)


def solve_equilibrium(phi, grounded, m: float, l: float, g: float = 9.81) -> Equilibrium:
    """Convenience wrapper around a cached EquilibriumSolver per (n, m, l, g)."""
    phi, grounded = _check_inputs(phi, grounded)
    return _cached_solver(phi.size + 1, float(m), float(l), float(g)).solve(phi, grounded)


def normal_forces_from_pitch_torques(
    phi, grounded, tau_hat, m: float, l: float, g: float = 9.81
) -> tuple[np.ndarray, float]:
    """p implied by given pitch torques, and the residual that says whether they belong here.

    Eq 33 is walked from the head: the roll row gives n_i, the pitch row f_i, the force row
    p_i (n_0 = f_0 = 0). The rows of the tail link, and p = 0 on lifted links, are then the
    test: their residual (max over all of eqs 34-36) is ~1e-12 for the torques of this shape
    and mask, and large for torques of another.
    """
    phi, grounded = _check_inputs(phi, grounded)
    tau = np.asarray(tau_hat, dtype=float)
    if tau.shape != phi.shape or not np.all(np.isfinite(tau)):
        raise ValueError(f"tau_hat must be finite with shape {phi.shape}, got {tau.shape}")
    c, s = np.cos(phi), np.sin(phi)
    n_roll, f, p = np.empty(phi.size), np.empty(phi.size), np.empty(phi.size + 1)
    walk(c, s, as_buffer(tau), float(m * g), float(l), n_roll, f, p, np.empty(2))  # eq 33
    residual = _residual(c, s, grounded, n_roll, tau, f, p, m * g, l)  # lifted p count here
    return np.where(grounded, p, 0.0), residual
