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
import osqp
import scipy.sparse as sp
from scipy.linalg import solve_triangular
from scipy.optimize import nnls

_HALF_PI = 0.5 * np.pi
DEGENERATE_STEP = 1e-7  # relative shape step off an isolated degenerate shape
RANK_TOL = 1e-10  # relative pivot below which the equality constraints count as rank-deficient
CHOLESKY_TOL = 1e-6  # normal equations square the conditioning: hand worse cases to QR
_CM_REASON = "centre of mass outside the support polygon"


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


def _check_inputs(phi, grounded, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    phi = np.asarray(phi, dtype=float)
    if phi.ndim != 1 or phi.size < 3 or (n is not None and phi.shape != (n - 1,)):
        want = f"({n - 1},)" if n is not None else "(n-1,) with n >= 4"
        raise ValueError(f"phi must have shape {want}, got {phi.shape}")
    if not np.all(np.isfinite(phi)) or np.any(np.abs(phi) >= _HALF_PI):
        raise ValueError("phi must be finite with every |phi_i| < pi/2 (range (-pi/2, pi/2))")
    grounded = np.asarray(grounded)
    if grounded.dtype != np.bool_ or grounded.shape != (phi.size + 1,):
        raise ValueError(
            f"grounded must be a bool array of shape ({phi.size + 1},), "
            f"got {grounded.dtype} {grounded.shape}"
        )
    return phi, grounded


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
    z = np.zeros(1)
    fp, tp, npd = (np.concatenate((z, v, z)) for v in (f, tau, n_roll))
    sp_, cp = np.concatenate((z, s, z)), np.concatenate((z, c, z))
    r1 = fp[1:] - fp[:-1] + p - mg  # eq 33a / 34
    r2 = sp_[:-1] * npd[:-1] + cp[1:] * tp[1:] - tp[:-1] - l * (fp[1:] + fp[:-1])  # 33b / 35
    r3 = npd[1:] - cp[:-1] * npd[:-1] - sp_[1:] * tp[1:]  # eq 33c / 36
    r4 = np.where(grounded, 0.0, p)
    return float(max(np.abs(r).max() for r in (r1, r2, r3, r4)))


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
        k = n - 1
        self._j = np.arange(k)
        self._ainv_l = np.linalg.inv(np.eye(k) + np.eye(k, k=-1)) / self.l  # (l A_top)^-1
        self._dc_sub = -np.eye(k, k=-1)  # constant part of D_c rows 1..n-1 (eq 37)
        self._tol_p = 1e-12 * max(1.0, n * self.mg)
        self._tol_res = 1e-9 * max(1.0, n * self.mg / 1e3)
        self._tol_fast = 1e-12 * max(1.0, n * self.mg / 1e2)
        self._active = np.zeros(n, dtype=bool)  # grounded links with p = 0 last time
        self._setup_osqp()

    def _setup_osqp(self) -> None:
        """Full QP in z = [n_roll, tau_hat, f, p]; sparsity fixed for every shape and mask."""
        n, k, j = self.n, self.n - 1, self._j
        cn, ct, cf, cp = 0, k, 2 * k, 3 * k  # column offsets
        r34, r35, r36, rb = 0, n, 2 * n, 3 * n  # row offsets
        groups = [  # (rows, cols, fixed value or None for phi-dependent)
            (r34 + j, cf + j, 1.0), (r34 + j + 1, cf + j, -1.0),  # eq 34: D f
            (r34 + np.arange(n), cp + np.arange(n), 1.0),  # eq 34: + p
            (r35 + j + 1, cn + j, None), (r35 + j, ct + j, None),  # eq 35: S_tilde n, D_c tau
            (r35 + j + 1, ct + j, -1.0),
            (r35 + j, cf + j, -self.l), (r35 + j + 1, cf + j, -self.l),  # eq 35: -l A f
            (r36 + j, cn + j, 1.0), (r36 + j + 1, cn + j, None),  # eq 36: D_bar_c n
            (r36 + j, ct + j, None),  # eq 36: -S_bar tau
            (rb + np.arange(n), cp + np.arange(n), 1.0),  # bounds on p
        ]
        rows = np.concatenate([g[0] for g in groups])
        cols = np.concatenate([g[1] for g in groups])
        vals = np.concatenate([np.full(g[0].size, 1.0 if g[2] is None else g[2]) for g in groups])
        order = np.lexsort((rows, cols))
        inv = np.empty_like(order)
        inv[order] = np.arange(order.size)
        starts = np.cumsum([0] + [g[0].size for g in groups])
        self._pos = [inv[starts[i]:starts[i + 1]] for i in (3, 4, 9, 10)]  # s, c, -c, -s
        self._adata = vals[order]
        nv, nr = 4 * n - 3, 4 * n
        indptr = np.concatenate(([0], np.cumsum(np.bincount(cols, minlength=nv))))
        diag = np.arange(ct, cf)
        P = sp.csc_matrix((np.ones(k), (diag, diag)), shape=(nv, nv))  # 1/2 ||tau_hat||^2
        self._l = np.zeros(nr)
        self._l[:n] = self.mg  # eq 34 right-hand side
        self._u = self._l.copy()
        self._prob = osqp.OSQP()
        self._set_data(np.full(k, 0.3), np.ones(n, dtype=bool), update=False)
        A = sp.csc_matrix((self._adata.copy(), rows[order], indptr), shape=(nr, nv))
        self._prob.setup(P, np.zeros(nv), A, self._l, self._u, verbose=False, eps_abs=1e-7,
                         eps_rel=1e-7, max_iter=20000, polishing=False, warm_starting=True)

    def _set_data(self, phi: np.ndarray, grounded: np.ndarray, update: bool = True) -> None:
        c, s = np.cos(phi), np.sin(phi)
        for pos, v in zip(self._pos, (s, c, -c, -s), strict=True):
            self._adata[pos] = v
        self._u[3 * self.n:] = np.where(grounded, np.inf, 0.0)  # 0 <= p_i <= inf or 0
        if update:
            self._prob.update(Ax=self._adata, u=self._u)

    def _reduce(self, c: np.ndarray, s: np.ndarray) -> None:
        """n_roll = N tau, f = F tau, p = m g e - K tau, and the two tail rows."""
        k, j = self.n - 1, self._j
        dbar = np.eye(k)
        dbar[j[1:], j[:-1]] = -c[:-1]  # eq 38, rows 1..n-1
        N = np.linalg.solve(dbar, np.diag(s))  # eq 36 with S_bar (39)
        G = self._dc_sub.copy()
        G[j, j] = c  # eq 37, rows 1..n-1
        G[1:] += s[:-1, None] * N[:-1]  # + S_tilde N (eq 40)
        F = self._ainv_l @ G  # eq 35, rows 1..n-1
        K = np.empty((self.n, k))
        K[0], K[1:-1], K[-1] = F[0], F[1:] - F[:-1], -F[-1]  # D F (eq 34)
        pitch = s[-1] * N[-1] - self.l * F[-1]
        pitch[-1] -= 1.0  # last row of eq 35
        self._N, self._F, self._K, self._tail = N, F, K, np.vstack((N[-1], pitch))

    def _min_norm(self, C: np.ndarray, d: np.ndarray, fast: bool) -> tuple[np.ndarray, np.ndarray]:
        """Minimum-norm tau with C tau = d, and nu with tau = C^T nu (fast, QR or SVD)."""
        self._rank_deficient = False
        if fast:  # normal equations plus one refinement step: cheapest for small n
            try:
                CC = C @ C.T
                dL = np.abs(np.diag(np.linalg.cholesky(CC)))  # pivots: the rank check
                if dL.size and dL.min() > CHOLESKY_TOL * dL.max():
                    nu = np.linalg.solve(CC, d)
                    nu += np.linalg.solve(CC, d - C @ (C.T @ nu))
                    return C.T @ nu, nu
            except np.linalg.LinAlgError:
                pass
        if C.shape[0] <= C.shape[1]:
            Q, R = np.linalg.qr(C.T)
            rd = np.abs(np.diag(R))
            if rd.size == 0 or rd.min() > RANK_TOL * rd.max():
                w = solve_triangular(R, d, trans="T", check_finite=False)
                return Q @ w, solve_triangular(R, w, check_finite=False)
            self._rank_deficient = True
        U, sv, Vt = np.linalg.svd(C, full_matrices=False)  # rank-deficient or overdetermined
        r = int(np.sum(sv > sv[0] * 1e-11)) if sv.size and sv[0] > 0 else 0
        w = (U[:, :r].T @ d) / sv[:r]
        return Vt[:r].T @ w, U[:, :r] @ (w / sv[:r])

    def _kkt(self, c, s, grounded, active):
        """Exact equality-constrained QP for the zero-force set ~grounded | active."""
        zero = ~grounded | active
        E = np.flatnonzero(zero)
        tail = self._tail[np.abs(self._tail).max(axis=1) > 0]  # roll row vanishes at phi = 0
        C = np.vstack((tail, self._K[E]))
        d = np.concatenate((np.zeros(tail.shape[0]), np.full(E.size, self.mg)))
        norms = np.linalg.norm(C, axis=1)
        norms[norms == 0] = 1.0
        C, d = C / norms[:, None], d / norms
        for fast in (True, False):
            tau, nu = self._min_norm(C, d, fast)
            p = self.mg - self._K @ tau
            p_free = np.where(zero, np.inf, p)
            p[zero] = 0.0
            n_roll, f = self._N @ tau, self._F @ tau
            res = _residual(c, s, grounded, n_roll, tau, f, p, self.mg, self.l)
            if res <= self._tol_fast:  # else redo with the backward-stable QR / SVD
                break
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
        """Active-set steps from a guess; None when KKT cannot be met in a few steps."""
        active = active & grounded
        for _ in range(8):
            out, ok_r, ok_p, ok_d, wp, wd = self._kkt(c, s, grounded, active)
            if ok_r and ok_p and ok_d:
                self._active = active
                return out
            if not ok_p:
                active[wp] = True
            elif wd >= 0 and (not ok_d or not ok_r):
                active[wd] = False
            else:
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

    def _solve(self, phi: np.ndarray, grounded: np.ndarray) -> Equilibrium:
        phi, grounded = _check_inputs(phi, grounded, self.n)
        n_g = int(grounded.sum())
        if n_g < 3:
            return self._infeasible(f"fewer than 3 grounded links (n_g={n_g})")
        c, s = np.cos(phi), np.sin(phi)
        self._reduce(c, s)
        out, ok_r, ok_p, ok_d, _, _ = self._kkt(c, s, grounded, self._active & grounded)
        if ok_r and ok_p and ok_d:  # last active set still satisfies KKT: optimal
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
        C = np.vstack((self._tail, self._K[lifted]))
        d = np.concatenate((np.zeros(2), np.full(lifted.size, self.mg)))
        norms = np.linalg.norm(C, axis=1)
        norms[norms < 1e-300] = 1.0
        C, d = C / norms[:, None], d / norms
        U, sv, Vt = np.linalg.svd(C, full_matrices=True)
        r = int(np.sum(sv > sv[0] * 1e-11)) if sv[0] > 0 else 0
        tau0 = Vt[:r].T @ ((U[:, :r].T @ d) / sv[:r])
        if np.abs(C @ tau0 - d).max() > 1e-9 * max(1.0, np.abs(d).max()):
            return "equations (34)-(36) have no solution for this shape and lifted set"
        KG = self._K[grounded]
        G = -KG @ Vt[r:].T  # p >= 0  <=>  G y >= h
        h = KG @ tau0 - self.mg
        scale = np.linalg.norm(KG, axis=1) * self.mg * self.l
        E = np.vstack((G.T, h[None, :])) / scale
        rhs = np.zeros(E.shape[0])
        rhs[-1] = 1.0
        u, rnorm = nnls(E, rhs)
        if rnorm < 1e-9:  # E u = e_last, u >= 0: no tau with p >= 0
            return _CM_REASON
        active = np.zeros(self.n, dtype=bool)
        active[np.flatnonzero(grounded)[u > 0]] = True
        return active

    def _osqp(self, phi, grounded, c, s) -> Equilibrium:
        """Fallback: OSQP on the full variables, then exact polish from its active set."""
        self._set_data(phi, grounded)
        for eps, polish in ((1e-7, False), (1e-10, True)):
            self._prob.update_settings(eps_abs=eps, eps_rel=eps, polishing=polish)
            res = self._prob.solve(raise_error=False)
            if res.info.status_val == osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE:
                return self._infeasible(_CM_REASON + " (OSQP)")
            x = np.asarray(res.x)
            if np.all(np.isfinite(x)):
                guess = grounded & (x[3 * self.n - 3:] < 1e-6 * self.mg)
                out = self._refine(c, s, grounded, guess)
                if out is not None:
                    return out
        self._prob.update_settings(eps_abs=1e-7, eps_rel=1e-7, polishing=False)
        return self._infeasible(f"OSQP: {res.info.status}; no accurate KKT point")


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
    k = phi.size
    n_roll, f = np.empty(k), np.empty(k)
    n_prev = f_prev = tau_prev = s_prev = c_prev = 0.0
    for i in range(k):  # link i + 1
        n_roll[i] = c_prev * n_prev + s[i] * tau[i]  # eq 33c
        f[i] = (s_prev * n_prev + c[i] * tau[i] - tau_prev) / l - f_prev  # eq 33b
        n_prev, f_prev, tau_prev, s_prev, c_prev = n_roll[i], f[i], tau[i], s[i], c[i]
    p = m * g - np.diff(np.concatenate(([0.0], f, [0.0])))  # eq 33a: p_i = m g - f_i + f_{i-1}
    residual = _residual(c, s, grounded, n_roll, tau, f, p, m * g, l)  # lifted p count here
    return np.where(grounded, p, 0.0), residual
