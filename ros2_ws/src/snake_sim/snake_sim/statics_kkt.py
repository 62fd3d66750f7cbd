"""The compiled common case of the vertical equilibrium (eqs 33-40): the problem reduced to the
pitch torques, its exact minimum-norm KKT solve by QR, the primal active-set steps, and the
residual of eq 33. Compiled by Cython at set-up (pure-Python mode: it also runs as plain
Python). statics.py holds the API and the rare paths (SVD, LDP, OSQP)."""

import cython
import numpy as np
from cython.cimports.libc.math import cos, fabs, sin, sqrt

COMPILED: bool = cython.compiled
RANK_TOL = 1e-10  # relative pivot below which the equality constraints count as rank-deficient


@cython.ccall
@cython.boundscheck(False)
@cython.wraparound(False)
def residual(c: cython.double[:], s: cython.double[:], grounded: cython.uchar[:],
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


@cython.ccall
@cython.boundscheck(False)
@cython.wraparound(False)
def active_step(active: cython.uchar[:], ok_r: cython.bint, ok_p: cython.bint,
                ok_d: cython.bint, worst_p: cython.Py_ssize_t,
                worst_d: cython.Py_ssize_t) -> cython.bint:
    """One primal active-set step on a KKT point that fails: free the zero-force link whose
    multiplier has the wrong sign, else hold the most negative normal force at zero, else
    free the worst link if the residual failed. False when no step applies."""
    if not ok_d and worst_d >= 0:  # a link held at zero wants to pull
        active[worst_d] = 0
    elif not ok_p:
        active[worst_p] = 1
    elif worst_d >= 0 and not ok_r:
        active[worst_d] = 0
    else:
        return False
    return True


@cython.cclass
class ReducedEquilibrium:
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
        acc = residual(self.c, self.s, grounded, self.n_roll, self.tau, self.f, self.p,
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
            if not active_step(active, self.ok_r, self.ok_p, self.ok_d, self.worst_p,
                               self.worst_d):
                return 0
        return 0

    @cython.ccall
    @cython.boundscheck(False)
    @cython.wraparound(False)
    def solve_path(self, phi: cython.double[:, :], grounded: cython.uchar[:],
                   active: cython.uchar[:], steps: cython.Py_ssize_t, p: cython.double[:, :],
                   tau_hat: cython.double[:, :]) -> cython.Py_ssize_t:
        """The shapes phi (S, n-1) in order under one mask: active-set steps from ``active``
        (carried from row to row, updated in place), else from none. Fills p and tau_hat row
        by row and returns the first row that needs the rare paths (S when none does)."""
        S: cython.Py_ssize_t = phi.shape[0]
        n: cython.Py_ssize_t = self.n
        i: cython.Py_ssize_t
        j: cython.Py_ssize_t
        code: cython.int
        work = np.zeros(n, dtype=np.uint8)
        w: cython.uchar[:] = work
        for i in range(S):
            self.reduce(phi[i])
            for j in range(n):
                w[j] = active[j] and grounded[j]
            code = self.refine(grounded, w, steps)
            if code == 0:
                for j in range(n):
                    w[j] = 0
                code = self.refine(grounded, w, steps)
            if code != 1:
                return i
            for j in range(n):
                active[j] = w[j]
                p[i, j] = self.p[j] if self.p[j] > 0.0 else 0.0
            for j in range(n - 1):
                tau_hat[i, j] = self.tau[j]
        return S
