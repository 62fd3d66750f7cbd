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

import cython
import numpy as np
from cython.cimports.libc.math import cos, fabs, sin, sqrt

# Compiled by Cython at set-up (pure-Python mode: this file also runs as plain Python). The
# common case (the last active set still satisfies KKT) runs in _Reduced; scipy and OSQP serve
# the rare robust paths and are imported only there.
COMPILED: bool = cython.compiled

_HALF_PI = 0.5 * np.pi
DEGENERATE_STEP = 1e-7  # relative shape step off an isolated degenerate shape
RANK_TOL = 1e-10  # relative pivot below which the equality constraints count as rank-deficient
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
    if not (phi.flags.writeable and grounded.flags.writeable):  # the kernels take buffers
        phi, grounded = phi.copy(), grounded.copy()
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


@cython.ccall
@cython.boundscheck(False)
@cython.wraparound(False)
def _residual_kernel(c: cython.double[:], s: cython.double[:], grounded: cython.uchar[:],
                     n_roll: cython.double[:], tau: cython.double[:], f: cython.double[:],
                     p: cython.double[:], mg: cython.double, l: cython.double) -> cython.double:
    """Max abs residual of the per-link equations (33) (== 34-36) and p = 0 when lifted."""
    n: cython.Py_ssize_t = p.shape[0]
    i: cython.Py_ssize_t
    worst: cython.double = 0.0
    r: cython.double
    f_lo: cython.double
    f_hi: cython.double
    t_lo: cython.double
    t_hi: cython.double
    n_lo: cython.double
    n_hi: cython.double
    s_lo: cython.double
    s_hi: cython.double
    c_lo: cython.double
    c_hi: cython.double
    for i in range(n):  # link i between joint i-1 (lo) and joint i (hi); no joint at the ends
        f_lo = f[i - 1] if i > 0 else 0.0
        t_lo = tau[i - 1] if i > 0 else 0.0
        n_lo = n_roll[i - 1] if i > 0 else 0.0
        s_lo = s[i - 1] if i > 0 else 0.0
        c_lo = c[i - 1] if i > 0 else 0.0
        f_hi = f[i] if i < n - 1 else 0.0
        t_hi = tau[i] if i < n - 1 else 0.0
        n_hi = n_roll[i] if i < n - 1 else 0.0
        s_hi = s[i] if i < n - 1 else 0.0
        c_hi = c[i] if i < n - 1 else 0.0
        r = fabs(f_hi - f_lo + p[i] - mg)  # eq 33a / 34
        worst = r if (r > worst or r != r) else worst
        r = fabs(s_lo * n_lo + c_hi * t_hi - t_lo - l * (f_hi + f_lo))  # eq 33b / 35
        worst = r if (r > worst or r != r) else worst
        r = fabs(n_hi - c_lo * n_lo - s_hi * t_hi)  # eq 33c / 36
        worst = r if (r > worst or r != r) else worst
        if not grounded[i]:
            r = fabs(p[i])
            worst = r if (r > worst or r != r) else worst
    return worst


def _residual(c, s, grounded, n_roll, tau, f, p, mg: float, l: float) -> float:
    """Max abs residual of the per-link equations (33) (== 34-36) and p = 0 when lifted."""
    arrays = (np.ascontiguousarray(a, dtype=float) for a in (c, s, n_roll, tau, f, p))
    c, s, n_roll, tau, f, p = arrays
    return _residual_kernel(c, s, np.ascontiguousarray(grounded, dtype=np.uint8), n_roll, tau, f,
                            p, float(mg), float(l))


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


@cython.cclass
class _Reduced:
    """The reduced problem of one shape (tau_hat the only unknowns) and its exact KKT solve by
    QR: the compiled common case of EquilibriumSolver."""

    n: cython.Py_ssize_t
    k: cython.Py_ssize_t
    l: cython.double
    mg: cython.double
    tol_p: cython.double
    tol_res: cython.double
    c: cython.double[:]
    s: cython.double[:]
    N: cython.double[:, :]
    F: cython.double[:, :]
    K: cython.double[:, :]
    tail: cython.double[:, :]
    C: cython.double[:, :]
    CC: cython.double[:, :]
    V: cython.double[:, :]
    beta: cython.double[:]
    nu: cython.double[:]
    d: cython.double[:]
    w: cython.double[:]
    tau: cython.double[:]
    p: cython.double[:]
    p_free: cython.double[:]
    n_roll: cython.double[:]
    f: cython.double[:]
    E: cython.Py_ssize_t[:]
    arrays = cython.declare(dict, visibility="readonly")
    ok_r = cython.declare(cython.bint, visibility="readonly")
    ok_p = cython.declare(cython.bint, visibility="readonly")
    ok_d = cython.declare(cython.bint, visibility="readonly")
    worst_p = cython.declare(cython.Py_ssize_t, visibility="readonly")
    worst_d = cython.declare(cython.Py_ssize_t, visibility="readonly")

    def __init__(self, n: int, l: float, mg: float, tol_p: float, tol_res: float) -> None:
        k = n - 1
        self.n, self.k, self.l, self.mg = n, k, l, mg
        self.tol_p, self.tol_res = tol_p, tol_res
        a = {"c": np.zeros(k), "s": np.zeros(k), "N": np.zeros((k, k)), "F": np.zeros((k, k)),
             "K": np.zeros((n, k)), "tail": np.zeros((2, k)), "C": np.zeros((n + 2, k)),
             "CC": np.zeros((n + 2, n + 2)), "V": np.zeros((n + 2, k)),
             "beta": np.zeros(n + 2), "nu": np.zeros(n + 2), "d": np.zeros(n + 2),
             "w": np.zeros(n + 2), "tau": np.zeros(k), "p": np.zeros(n), "p_free": np.zeros(n),
             "n_roll": np.zeros(k), "f": np.zeros(k), "E": np.zeros(n, dtype=np.intp)}
        self.arrays = a
        self.c, self.s, self.N, self.F, self.K = a["c"], a["s"], a["N"], a["F"], a["K"]
        self.tail, self.C, self.CC, self.nu, self.d = a["tail"], a["C"], a["CC"], a["nu"], a["d"]
        self.V, self.beta = a["V"], a["beta"]
        self.w, self.tau, self.p, self.p_free = a["w"], a["tau"], a["p"], a["p_free"]
        self.n_roll, self.f, self.E = a["n_roll"], a["f"], a["E"]

    @cython.ccall
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def reduce(self, phi: cython.double[:]) -> cython.void:
        """n_roll = N tau, f = F tau, p = m g e - K tau, and the two tail rows."""
        k: cython.Py_ssize_t = self.k
        i: cython.Py_ssize_t
        j: cython.Py_ssize_t
        g: cython.double
        for i in range(k):
            self.c[i] = cos(phi[i])
            self.s[i] = sin(phi[i])
        for i in range(k):  # eq 36 with S_bar (39): D_bar_c rows 1..n-1 (38), walked from the head
            for j in range(k):
                self.N[i, j] = self.c[i - 1] * self.N[i - 1, j] if (i > 0 and j < i) else 0.0
            self.N[i, i] = self.s[i]
        for i in range(k):  # eq 35, rows 1..n-1: l A_top F = D_c + S_tilde N (37, 40)
            for j in range(k):
                g = self.c[i] if j == i else (-1.0 if j == i - 1 else 0.0)
                if i > 0:
                    g += self.s[i - 1] * self.N[i - 1, j]
                self.F[i, j] = g / self.l - (self.F[i - 1, j] if i > 0 else 0.0)
        for j in range(k):  # D F (eq 34)
            self.K[0, j] = self.F[0, j]
            for i in range(1, k):
                self.K[i, j] = self.F[i, j] - self.F[i - 1, j]
            self.K[k, j] = -self.F[k - 1, j]
            self.tail[0, j] = self.N[k - 1, j]
            self.tail[1, j] = self.s[k - 1] * self.N[k - 1, j] - self.l * self.F[k - 1, j]
        self.tail[1, k - 1] -= 1.0  # last row of eq 35

    @cython.ccall
    @cython.boundscheck(False)
    @cython.wraparound(False)
    @cython.cdivision(True)
    def kkt(self, grounded: cython.uchar[:], active: cython.uchar[:]) -> cython.bint:
        """Minimum-norm tau for the zero-force set ~grounded | active: C tau = d (tail rows,
        p = 0 there) by Householder QR of C^T. False when C is rank-deficient or has more rows
        than columns (then the SVD decides); else the solution and its KKT flags ok_r, ok_p,
        ok_d are set."""
        n: cython.Py_ssize_t = self.n
        k: cython.Py_ssize_t = self.k
        i: cython.Py_ssize_t
        j: cython.Py_ssize_t
        r: cython.Py_ssize_t = 0
        m: cython.Py_ssize_t
        n_e: cython.Py_ssize_t = 0
        n_tail: cython.Py_ssize_t
        acc: cython.double
        big: cython.double
        dmax: cython.double = 0.0
        dmin: cython.double = 1e300
        for i in range(2):  # the roll row vanishes at phi = 0
            big = 0.0
            for j in range(k):
                big = fabs(self.tail[i, j]) if fabs(self.tail[i, j]) > big else big
            if big > 0.0:
                for j in range(k):
                    self.C[r, j] = self.tail[i, j]
                self.d[r] = 0.0
                r += 1
        n_tail = r
        for i in range(n):
            if (not grounded[i]) or active[i]:
                self.E[n_e] = i
                n_e += 1
                for j in range(k):
                    self.C[r, j] = self.K[i, j]
                self.d[r] = self.mg
                r += 1
        for i in range(r):  # unit rows
            acc = 0.0
            for j in range(k):
                acc += self.C[i, j] * self.C[i, j]
            acc = sqrt(acc)
            if acc == 0.0:
                acc = 1.0
            for j in range(k):
                self.C[i, j] /= acc
            self.d[i] /= acc
        if r > k:
            return False  # more zero forces than torques: least squares (SVD) decides
        for j in range(r):  # Householder QR of C^T (rows of C are its columns): C^T = Q R
            acc = 0.0
            for m in range(j, k):
                acc += self.C[j, m] * self.C[j, m]
            acc = sqrt(acc)
            if acc == 0.0:
                return False
            big = -acc if self.C[j, j] >= 0.0 else acc  # R[j, j]
            for m in range(j, k):
                self.V[j, m] = self.C[j, m]
            self.V[j, j] -= big
            acc = 0.0
            for m in range(j, k):
                acc += self.V[j, m] * self.V[j, m]
            self.beta[j] = 2.0 / acc if acc > 0.0 else 0.0
            self.CC[j, j] = big
            dmax = fabs(big) if fabs(big) > dmax else dmax
            dmin = fabs(big) if fabs(big) < dmin else dmin
            for i in range(j + 1, r):
                acc = 0.0
                for m in range(j, k):
                    acc += self.V[j, m] * self.C[i, m]
                acc *= self.beta[j]
                for m in range(j, k):
                    self.C[i, m] -= acc * self.V[j, m]
                self.CC[j, i] = self.C[i, j]  # R[j, i]
        if not dmin > RANK_TOL * dmax:
            return False  # rank-deficient: the SVD path flags the degenerate shape
        for i in range(r):  # R^T w = d
            acc = self.d[i]
            for j in range(i):
                acc -= self.CC[j, i] * self.w[j]
            self.w[i] = acc / self.CC[i, i]
        for i in range(r - 1, -1, -1):  # R nu = w
            acc = self.w[i]
            for j in range(i + 1, r):
                acc -= self.CC[i, j] * self.nu[j]
            self.nu[i] = acc / self.CC[i, i]
        for m in range(k):  # tau = Q [w; 0]
            self.tau[m] = self.w[m] if m < r else 0.0
        for j in range(r - 1, -1, -1):
            acc = 0.0
            for m in range(j, k):
                acc += self.V[j, m] * self.tau[m]
            acc *= self.beta[j]
            for m in range(j, k):
                self.tau[m] -= acc * self.V[j, m]
        for i in range(n):  # p = m g e - K tau (eq 34 reduced)
            acc = self.mg
            for j in range(k):
                acc -= self.K[i, j] * self.tau[j]
            if (not grounded[i]) or active[i]:
                self.p_free[i] = 1e308 * 10.0
                self.p[i] = 0.0
            else:
                self.p_free[i] = acc
                self.p[i] = acc
        for i in range(k):
            acc = 0.0
            big = 0.0
            for j in range(i + 1):  # N and F are lower triangular
                acc += self.N[i, j] * self.tau[j]
            for j in range(k):
                big += self.F[i, j] * self.tau[j]
            self.n_roll[i] = acc
            self.f[i] = big
        acc = _residual_kernel(self.c, self.s, grounded, self.n_roll, self.tau, self.f, self.p,
                               self.mg, self.l)
        self.ok_r = acc <= self.tol_res
        self.worst_p = 0
        for i in range(n):
            if self.p_free[i] < self.p_free[self.worst_p]:
                self.worst_p = i
        self.ok_p = self.p_free[self.worst_p] >= -self.tol_p
        big = 1.0  # max(1, |nu|)
        for i in range(r):
            big = fabs(self.nu[i]) if fabs(self.nu[i]) > big else big
        self.worst_d = -1
        acc = -1e308 * 10.0
        for i in range(n_e):  # multiplier of p_k >= 0 (active grounded k) is -nu_k / norm_k
            if grounded[self.E[i]] and self.nu[n_tail + i] > acc:
                acc = self.nu[n_tail + i]
                self.worst_d = self.E[i]
            elif self.worst_d < 0 and acc == -1e308 * 10.0:
                self.worst_d = self.E[i]
        self.ok_d = n_e == 0 or acc <= 1e-9 * big
        return True

    @cython.ccall
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def refine(self, grounded: cython.uchar[:], active: cython.uchar[:],
               steps: cython.Py_ssize_t) -> cython.int:
        """Primal active-set steps from ``active`` (updated in place), each adding the most
        negative normal force or dropping the worst multiplier: 1 at a KKT point (the
        optimum), 0 when none is met within ``steps``, -1 when a step needs the SVD."""
        _it: cython.Py_ssize_t
        for _it in range(steps):
            if not self.kkt(grounded, active):
                return -1
            if self.ok_r and self.ok_p and self.ok_d:
                return 1
            if not self.ok_p:
                active[self.worst_p] = 1
            elif self.worst_d >= 0 and (not self.ok_d or not self.ok_r):
                active[self.worst_d] = 0
            else:
                return 0
        return 0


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
        self._active = np.zeros(n, dtype=bool)  # grounded links with p = 0 last time
        self._fast = _Reduced(n, self.l, self.mg, self._tol_p, self._tol_res)
        arrays = self._fast.arrays
        self._N, self._F, self._K, self._tail = (arrays[k] for k in ("N", "F", "K", "tail"))
        self._prob = None  # OSQP, set up on first use

    def _fast_result(self) -> Equilibrium:
        a = self._fast.arrays
        return Equilibrium("solved", np.maximum(a["p"], 0.0), a["tau"].copy(),
                           a["n_roll"].copy(), a["f"].copy())

    def _setup_osqp(self) -> None:
        """Full QP in z = [n_roll, tau_hat, f, p]; sparsity fixed for every shape and mask."""
        import osqp
        import scipy.sparse as sp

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

    def _reduce(self, phi: np.ndarray) -> None:
        """n_roll = N tau, f = F tau, p = m g e - K tau, and the two tail rows (in _fast)."""
        self._fast.reduce(phi)

    def _min_norm(self, C: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Minimum-norm tau with C tau = d, and nu with tau = C^T nu, by SVD: for the systems
        _Reduced.kkt hands back, rank-deficient (a degenerate shape) or with more rows than
        columns (least squares)."""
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
        tail = self._tail[np.abs(self._tail).max(axis=1) > 0]  # roll row vanishes at phi = 0
        C = np.vstack((tail, self._K[E]))
        d = np.concatenate((np.zeros(tail.shape[0]), np.full(E.size, self.mg)))
        norms = np.linalg.norm(C, axis=1)
        norms[norms == 0] = 1.0
        C, d = C / norms[:, None], d / norms
        tau, nu = self._min_norm(C, d)
        p = self.mg - self._K @ tau
        p_free = np.where(zero, np.inf, p)
        p[zero] = 0.0
        n_roll, f = self._N @ tau, self._F @ tau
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
        steps run compiled (_Reduced.refine) until one needs the SVD; then here."""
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

    def solve_path(self, phi: np.ndarray, grounded: np.ndarray, phi_dot: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """solve() for the shapes along a motion, phi and phi_dot (S, n-1), under one mask.

        Returns p (S, n), tau_hat (S, n-1) and solved (S,); rows that are not solved hold NaN.
        Each row is the solve() of that row, in order (the active set carries over).
        """
        phi = np.ascontiguousarray(phi, dtype=float)
        S = phi.shape[0]
        p, tau_hat = np.full((S, self.n), np.nan), np.full((S, self.n - 1), np.nan)
        solved = np.zeros(S, dtype=bool)
        if S:
            _check_inputs(phi[0], grounded, self.n)
            if not (np.all(np.isfinite(phi)) and np.all(np.abs(phi) < _HALF_PI)):
                raise ValueError("phi must be finite with every |phi_i| < pi/2 "
                                 "(range (-pi/2, pi/2))")
        fast = self._fast
        grounded = np.ascontiguousarray(grounded, dtype=bool)
        g8 = grounded.view(np.uint8)
        enough = np.count_nonzero(grounded) >= 3
        a = fast.arrays
        steps = max(8, self.n)
        for i in range(S):
            if enough:
                fast.reduce(phi[i])
                for start in (self._active, None):
                    active = start & grounded if start is not None else np.zeros(self.n, bool)
                    code = fast.refine(g8, active.view(np.uint8), steps)
                    if code == 1:
                        self._active = active
                        p[i] = np.maximum(a["p"], 0.0)
                        tau_hat[i] = a["tau"]
                        solved[i] = True
                        break
                    if code == -1:
                        break
                if solved[i]:
                    continue
            eq = self.solve(phi[i], grounded, phi_dot[i])
            if eq.solved:
                p[i], tau_hat[i], solved[i] = eq.p, eq.tau_hat, True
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
        from scipy.optimize import nnls

        u, rnorm = nnls(E, rhs)
        if rnorm < 1e-9:  # E u = e_last, u >= 0: no tau with p >= 0
            return _CM_REASON
        active = np.zeros(self.n, dtype=bool)
        active[np.flatnonzero(grounded)[u > 0]] = True
        return active

    def _osqp(self, phi, grounded, c, s) -> Equilibrium:
        """Fallback: OSQP on the full variables, then exact polish from its active set."""
        import osqp

        if self._prob is None:
            self._setup_osqp()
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
