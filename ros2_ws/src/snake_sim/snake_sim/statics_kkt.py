# cython: boundscheck=False, wraparound=False, cdivision=True
"""The compiled common case of the vertical equilibrium (eqs 33-40), O(n): eq 33 walked from the
head, the exact minimum-norm KKT solve by an orthogonal recursion along the chain (QR of C^T,
row by row; docs/model.md, "Equilibrium"), the primal active-set steps, and the residual of
eq 33. Compiled by Cython at set-up (pure-Python mode: it also runs as plain Python).
statics.py holds the API and the rare paths (SVD, LDP, OSQP)."""

import cython
import numpy as np
from cython.cimports.libc.math import cos, fabs, sin, sqrt

COMPILED: bool = cython.compiled
RANK_TOL = 1e-10  # relative distance of a unit row from the rows before it: rank-deficient


@cython.cfunc
@cython.inline
def _step(c_lo: cython.double, s_lo: cython.double, c_hi: cython.double, s_hi: cython.double,
          l: cython.double, n_lo: cython.double, f_lo: cython.double, t_lo: cython.double,
          t_hi: cython.double) -> tuple[cython.double, cython.double]:
    """n_i and f_i of link i's eqs 33c and 33b from joint i-1 (lo) and tau_i (hi)."""
    return c_lo * n_lo + s_hi * t_hi, (s_lo * n_lo + c_hi * t_hi - t_lo) / l - f_lo  # eq 33c, b


@cython.ccall
def walk(c: cython.double[:], s: cython.double[:], tau: cython.double[:], mg: cython.double,
         l: cython.double, n_roll: cython.double[:], f: cython.double[:], p: cython.double[:],
         ends: cython.double[:]) -> cython.void:
    """Eq 33 walked from the head for given pitch torques: n_roll and f (joints 1..n-1) from
    rows c and b of links 1..n-1, p (every link) from row a, and in ``ends`` what is left of
    the tail link's rows c and b: n_{n-1} and s n_{n-1} - tau_{n-1} - l f_{n-1} (zero when
    tau belongs to this shape)."""
    k: cython.Py_ssize_t = tau.shape[0]
    cython.declare(i=cython.Py_ssize_t, n_lo=cython.double, f_lo=cython.double,
                   t_lo=cython.double, c_lo=cython.double, s_lo=cython.double)
    n_lo = f_lo = t_lo = c_lo = s_lo = 0.0
    for i in range(k):
        n_roll[i], f[i] = _step(c_lo, s_lo, c[i], s[i], l, n_lo, f_lo, t_lo, tau[i])
        p[i] = mg - f[i] + f_lo  # eq 33a
        n_lo, f_lo, t_lo, c_lo, s_lo = n_roll[i], f[i], tau[i], c[i], s[i]
    p[k] = mg + f_lo
    ends[0] = n_lo
    ends[1] = s_lo * n_lo - t_lo - l * f_lo


@cython.ccall
def residual(c: cython.double[:], s: cython.double[:], grounded: cython.uchar[:],
             n_roll: cython.double[:], tau: cython.double[:], f: cython.double[:],
             p: cython.double[:], mg: cython.double, l: cython.double) -> cython.double:
    """Max abs residual of the per-link equations (33) (== 34-36) and p = 0 when lifted."""
    n: cython.Py_ssize_t = p.shape[0]
    worst: cython.double = 0.0
    r = cython.declare(cython.double[4])
    cython.declare(i=cython.Py_ssize_t, m=cython.Py_ssize_t, n_i=cython.double,
                   f_i=cython.double, lo=cython.bint, hi=cython.bint)
    for i in range(n):  # link i between joint i-1 (lo) and joint i (hi); no joint at the ends
        lo, hi = i > 0, i < n - 1
        n_i, f_i = _step(c[i - 1] if lo else 0.0, s[i - 1] if lo else 0.0, c[i] if hi else 0.0,
                         s[i] if hi else 0.0, l, n_roll[i - 1] if lo else 0.0,
                         f[i - 1] if lo else 0.0, tau[i - 1] if lo else 0.0,
                         tau[i] if hi else 0.0)
        r[0] = (f[i] if hi else 0.0) - (f[i - 1] if lo else 0.0) + p[i] - mg  # eq 33a / 34
        r[1] = l * ((f[i] if hi else 0.0) - f_i)  # eq 33b / 35
        r[2] = (n_roll[i] if hi else 0.0) - n_i  # eq 33c / 36
        r[3] = 0.0 if grounded[i] else p[i]
        for m in range(4):
            worst = fabs(r[m]) if (fabs(r[m]) > worst or r[m] != r[m]) else worst
    return worst


@cython.ccall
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
class ChainEquilibrium:
    """The equilibrium of one shape and its exact minimum-norm KKT solve by the recursion of
    the module docstring: the compiled common case of EquilibriumSolver. Row j of the system
    (E rows from the head, then link n's, then the tail rows) is w[j] . [Z_{g-1}; e_g] at
    group g = group[j] (group n-1: [Z_{n-2}; 0]); eta[j] its norm. C declarations: the .pxd."""

    def __init__(self, n: int, l: float, mg: float, tol_p: float, tol_res: float) -> None:
        k = n - 1
        self.n, self.k, self.l, self.mg = n, k, l, mg
        self.tol_p, self.tol_res = tol_p, tol_res
        a = {"c": np.zeros(k), "s": np.zeros(k), "eta_e": np.zeros(n), "eta_t": np.zeros(2),
             "G": np.zeros((4, 4)), "Y": np.zeros((4, 4)), "A": np.zeros((3, 4)),
             "x": np.zeros(4), "w": np.zeros((n + 2, 4)), "yq": np.zeros((n + 2, 4)),
             "d": np.zeros(n + 2), "om": np.zeros(n + 2), "eta": np.zeros(n + 2),
             "nu": np.zeros(n + 2), "group": np.zeros(n + 2, dtype=np.intp),
             "rho": np.zeros((n + 2, 4)), "hv": np.zeros((n, 3, 4)), "hb": np.zeros((n, 3)),
             "tau": np.zeros(k), "p": np.zeros(n), "p_free": np.zeros(n),
             "n_roll": np.zeros(k), "f": np.zeros(k), "ends": np.zeros(2)}
        self.arrays = a
        self.c, self.s, self.eta_e, self.eta_t = a["c"], a["s"], a["eta_e"], a["eta_t"]
        self.G, self.Y, self.A, self.x = a["G"], a["Y"], a["A"], a["x"]
        self.w, self.yq, self.d, self.om = a["w"], a["yq"], a["d"], a["om"]
        self.eta, self.nu, self.group = a["eta"], a["nu"], a["group"]
        self.rho, self.hv, self.hb = a["rho"], a["hv"], a["hb"]
        self.tau, self.p, self.p_free = a["tau"], a["p"], a["p_free"]
        self.n_roll, self.f, self.ends = a["n_roll"], a["f"], a["ends"]

    @cython.cfunc
    def _row(self, g: cython.Py_ssize_t, w: cython.double[:]) -> cython.void:
        """The coefficients w of link g's zero-force row K_g (g = n-1: the tail link's)."""
        if g < self.k:  # K_g = f_g - f_{g-1} (eq 34) with f_g from eq 33b
            w[0], w[1] = self.s[g - 1] / self.l if g > 0 else 0.0, -2.0
            w[2], w[3] = -1.0 / self.l, self.c[g] / self.l
        else:
            w[0], w[1], w[2], w[3] = 0.0, -1.0, 0.0, 0.0

    @cython.cfunc
    def _advance(self, M: cython.double[:, :], g: cython.Py_ssize_t, m: cython.Py_ssize_t,
                 out: cython.double[:, :]) -> cython.void:
        """out[:, j] = T_g M[:, j] for the m columns of M (rows [Z_{g-1}; e_g] -> Z_g)."""
        j: cython.Py_ssize_t
        c_lo: cython.double = self.c[g - 1] if g > 0 else 0.0
        s_lo: cython.double = self.s[g - 1] if g > 0 else 0.0
        for j in range(m):
            out[0, j], out[1, j] = _step(c_lo, s_lo, self.c[g], self.s[g], self.l, M[0, j],
                                         M[1, j], M[2, j], M[3, j])
            out[2, j] = M[3, j]

    @cython.ccall
    def reduce(self, phi: cython.double[:]) -> cython.void:
        """c, s of the shape and the norms of its rows (the Gram of Z_i carried forward)."""
        k: cython.Py_ssize_t = self.k
        cython.declare(i=cython.Py_ssize_t, a=cython.Py_ssize_t, b=cython.Py_ssize_t,
                       acc=cython.double)
        w: cython.double[:] = self.w[0]
        G: cython.double[:, :] = self.G
        A: cython.double[:, :] = self.A
        self.roll = False
        for i in range(k):
            self.c[i] = cos(phi[i])
            self.s[i] = sin(phi[i])
            self.roll = self.roll or self.s[i] != 0.0  # else the roll row vanishes
        G[:, :] = 0.0
        for i in range(k + 1):
            G[3, 3] = 1.0 if i < k else 0.0  # e_i, orthogonal to Z_{i-1}
            self._row(i, w)
            acc = 0.0
            for a in range(4):
                for b in range(4):
                    acc += w[a] * G[a, b] * w[b]
            self.eta_e[i] = sqrt(acc)
            if i < k:  # G <- T G T^T
                self._advance(G, i, 4, A)
                for a in range(3):
                    for b in range(4):
                        G[b, a] = A[a, b]
                self._advance(G, i, 3, A)
                for a in range(3):
                    for b in range(3):
                        G[a, b] = A[a, b]
                    G[a, 3] = 0.0
                    G[3, a] = 0.0
        self.eta_t[0] = sqrt(G[0, 0])  # n_{n-1}
        w[0], w[1], w[2], w[3] = self.s[k - 1], -self.l, -1.0, 0.0  # s n - tau - l f
        acc = 0.0
        for a in range(3):
            for b in range(3):
                acc += w[a] * G[a, b] * w[b]
        self.eta_t[1] = sqrt(acc)

    @cython.cfunc
    def _orthogonalise(self, j: cython.Py_ssize_t, rhs: cython.double) -> cython.double:
        """Row j against the rows before it: its distance from them d[j] (returned), its new
        direction q_j (coordinates rho[j], and yq[j] = [Z; e] q_j), the component om[j] of the
        solution along it, and the state x of the partial solution and the factor Y updated."""
        cython.declare(a=cython.Py_ssize_t, b=cython.Py_ssize_t)
        rho = cython.declare(cython.double[4])
        dist: cython.double = 0.0
        acc: cython.double = rhs
        for b in range(4):
            rho[b] = 0.0
            for a in range(4):
                rho[b] += self.w[j, a] * self.Y[a, b]
            dist += rho[b] * rho[b]
        dist = sqrt(dist)
        self.d[j] = dist
        if dist == 0.0:
            return 0.0
        for a in range(4):
            rho[a] /= dist
            self.rho[j, a] = rho[a]
        for a in range(4):
            self.yq[j, a] = 0.0
            for b in range(4):
                self.yq[j, a] += self.Y[a, b] * rho[b]
            acc -= self.w[j, a] * self.x[a]
        self.om[j] = acc / dist
        for a in range(4):
            self.x[a] += self.om[j] * self.yq[j, a]
            for b in range(4):
                self.Y[a, b] -= self.yq[j, a] * rho[b]
        return dist

    @cython.cfunc
    def _compress(self, g: cython.Py_ssize_t) -> cython.void:
        """Y[:3, :3] with the Gram of A (3 x 4): LQ, A H = [L 0], by Householder reflections
        from the right, kept in hv[g], hb[g] (the next basis is the current one times H)."""
        A: cython.double[:, :] = self.A
        cython.declare(r=cython.Py_ssize_t, q=cython.Py_ssize_t, m=cython.Py_ssize_t,
                       norm=cython.double, beta=cython.double, proj=cython.double)
        v = cython.declare(cython.double[4])
        for r in range(3):
            norm = 0.0
            for m in range(r, 4):
                norm += A[r, m] * A[r, m]
            norm = sqrt(norm)
            self.hb[g, r] = 0.0
            if norm == 0.0:
                continue
            for m in range(r, 4):
                v[m] = A[r, m]
            v[r] += norm if A[r, r] >= 0.0 else -norm
            beta = 0.0
            for m in range(r, 4):
                beta += v[m] * v[m]
            beta = 2.0 / beta
            for m in range(4):
                self.hv[g, r, m] = v[m] if m >= r else 0.0
            self.hb[g, r] = beta
            for q in range(r, 3):
                proj = 0.0
                for m in range(r, 4):
                    proj += A[q, m] * v[m]
                proj *= beta
                for m in range(r, 4):
                    A[q, m] -= proj * v[m]
        for r in range(3):
            for m in range(3):
                self.Y[r, m] = A[r, m] if m <= r else 0.0

    @cython.ccall
    def kkt(self, grounded: cython.uchar[:], active: cython.uchar[:]) -> cython.bint:
        """Minimum-norm tau for the zero-force set ~grounded | active: C tau = d (p = 0 there,
        the tail rows). False when C is rank-deficient (a unit row within RANK_TOL of the rows
        before it) or has more rows than columns (then the SVD decides); else the solution,
        its multipliers nu (of the unit rows) and its KKT flags ok_r, ok_p, ok_d are set."""
        n: cython.Py_ssize_t = self.n
        k: cython.Py_ssize_t = self.k
        r: cython.Py_ssize_t = 0
        n_e: cython.Py_ssize_t = 0
        cython.declare(g=cython.Py_ssize_t, i=cython.Py_ssize_t, j=cython.Py_ssize_t,
                       acc=cython.double, big=cython.double, gn=cython.double,
                       gf=cython.double, c_lo=cython.double, s_lo=cython.double)
        dmax: cython.double = 0.0
        dmin: cython.double = 1e300
        gam = cython.declare(cython.double[4])
        bet = cython.declare(cython.double[4])
        b: cython.Py_ssize_t
        Y: cython.double[:, :] = self.Y
        x: cython.double[:] = self.x
        for i in range(n):
            n_e += (not grounded[i]) or active[i]
        if n_e + 1 + self.roll > k:
            return False  # more zero forces than torques: least squares (SVD) decides
        Y[:, :] = 0.0
        x[:] = 0.0
        for g in range(n):  # forward: Gram-Schmidt of the rows of group g, then T_g
            for i in range(4):
                Y[3, i] = 0.0
                Y[i, 3] = 0.0
            Y[3, 3] = 1.0 if g < k else 0.0
            x[3] = 0.0
            if (not grounded[g]) or active[g]:  # p_g = 0: K_g tau = m g
                self._row(g, self.w[r])
                self.group[r], self.eta[r] = g, self.eta_e[g]
                self._orthogonalise(r, self.mg)
                r += 1
            if g == k:  # the tail rows: n_{n-1} = 0 (when it does not vanish), eq 35's last
                if self.roll:
                    self.w[r, 0], self.w[r, 1], self.w[r, 2], self.w[r, 3] = 1.0, 0.0, 0.0, 0.0
                    self.group[r], self.eta[r] = g, self.eta_t[0]
                    self._orthogonalise(r, 0.0)
                    r += 1
                self.w[r, 0], self.w[r, 1] = self.s[k - 1], -self.l
                self.w[r, 2], self.w[r, 3] = -1.0, 0.0
                self.group[r], self.eta[r] = g, self.eta_t[1]
                self._orthogonalise(r, 0.0)
                r += 1
            else:
                self._advance(Y, g, 4, self.A)
                self._compress(g)
                x[0], x[1] = _step(self.c[g - 1] if g > 0 else 0.0,
                                   self.s[g - 1] if g > 0 else 0.0, self.c[g], self.s[g],
                                   self.l, x[0], x[1], x[2], x[3])
                x[2] = x[3]
        for j in range(r):
            acc = self.d[j] / self.eta[j]  # the distance of unit row j: |R_jj| of unit rows
            dmax = acc if acc > dmax else dmax
            dmin = acc if acc < dmin else dmin
        if not dmin > RANK_TOL * dmax:
            return False  # rank-deficient: the SVD path flags the degenerate shape
        for i in range(4):
            gam[i] = 0.0
            bet[i] = 0.0
        j = r - 1
        for g in range(n - 1, -1, -1):  # back: tau = Q w by the H_g, R nu = w by T_g^T
            if g < k:
                c_lo = self.c[g - 1] if g > 0 else 0.0
                s_lo = self.s[g - 1] if g > 0 else 0.0
                gn, gf = gam[0], gam[1]
                gam[3] = self.s[g] * gn + self.c[g] / self.l * gf + gam[2]
                gam[0] = c_lo * gn + s_lo / self.l * gf
                gam[1] = -gf
                gam[2] = -gf / self.l
                bet[3] = 0.0
                for b in range(2, -1, -1):  # [U_g coordinates; 0] -> [U_{g-1}; e_g] ones
                    acc = 0.0
                    for i in range(4):
                        acc += self.hv[g, b, i] * bet[i]
                    for i in range(4):
                        bet[i] -= self.hb[g, b] * acc * self.hv[g, b, i]
            while j >= 0 and self.group[j] == g:
                acc = self.om[j]
                big = 0.0  # q_j . tau so far: zero but for rounding, which this corrects
                for i in range(4):
                    acc -= gam[i] * self.yq[j, i]
                    big += self.rho[j, i] * bet[i]
                self.nu[j] = acc / self.d[j]
                for i in range(4):
                    gam[i] += self.nu[j] * self.w[j, i]
                    bet[i] += (self.om[j] - big) * self.rho[j, i]
                self.nu[j] *= self.eta[j]  # the multiplier of the unit row
                j -= 1
            if g < k:
                self.tau[g] = bet[3]
        walk(self.c, self.s, self.tau, self.mg, self.l, self.n_roll, self.f, self.p, self.ends)
        for i in range(n):
            if (not grounded[i]) or active[i]:
                self.p_free[i] = 1e308 * 10.0
                self.p[i] = 0.0
            else:
                self.p_free[i] = self.p[i]
        acc = residual(self.c, self.s, grounded, self.n_roll, self.tau, self.f, self.p,
                       self.mg, self.l)
        self.ok_r = acc <= self.tol_res
        self.worst_p = 0
        for i in range(n):
            if self.p_free[i] < self.p_free[self.worst_p]:
                self.worst_p = i
        self.ok_p = self.p_free[self.worst_p] >= -self.tol_p
        big = 1.0  # max(1, |nu|)
        for j in range(r):
            big = fabs(self.nu[j]) if fabs(self.nu[j]) > big else big
        self.worst_d = -1
        acc = -1e308 * 10.0
        for j in range(n_e):  # multiplier of p_g >= 0 (active grounded g) is -nu_j / norm_j
            g = self.group[j]  # the link
            if grounded[g] and self.nu[j] > acc:
                acc = self.nu[j]
                self.worst_d = g
            elif self.worst_d < 0 and acc == -1e308 * 10.0:
                self.worst_d = g
        self.ok_d = n_e == 0 or acc <= 1e-9 * big
        return True

    @cython.ccall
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
    def solve_path(self, phi: cython.double[:, :], grounded: cython.uchar[:],
                   active: cython.uchar[:], steps: cython.Py_ssize_t, p: cython.double[:, :],
                   tau_hat: cython.double[:, :]) -> cython.Py_ssize_t:
        """The shapes phi (S, n-1) in order under one mask: active-set steps from ``active``
        (carried from row to row, updated in place), else from none. Fills p and tau_hat row
        by row and returns the first row that needs the rare paths (S when none does)."""
        S: cython.Py_ssize_t = phi.shape[0]
        n: cython.Py_ssize_t = self.n
        cython.declare(i=cython.Py_ssize_t, j=cython.Py_ssize_t, code=cython.int)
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
