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
RANK_TOL = cython.declare(cython.double, 1e-10)  # relative distance of a unit row from the rows before it: rank-deficient
BATCH_STEPS = cython.declare(cython.int, 4)  # active-set steps of refine that may change every violation at once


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
    docs/model.md: the compiled common case of EquilibriumSolver. Row j of C (the zero-force
    rows from the head, then the tail rows) is w[j] . [Z_{g-1}; e_g] at group g = group[j]
    (group n-1: [Z_{n-2}; 0]), eta[j] its norm. C declarations: statics_kkt.pxd."""

    def __init__(self, n: int, l: float, mg: float, tol_p: float, tol_res: float) -> None:
        k = n - 1
        self.n, self.k, self.l, self.mg = n, k, l, mg
        self.tol_p, self.tol_res = tol_p, tol_res
        a = {"c": np.zeros(k), "s": np.zeros(k), "eta_e": np.zeros(n), "eta_t": np.zeros(2),
             "w": np.zeros((n + 2, 4)), "yq": np.zeros((n + 2, 4)), "rho": np.zeros((n + 2, 4)),
             "d": np.zeros(n + 2), "om": np.zeros(n + 2), "eta": np.zeros(n + 2),
             "nu": np.zeros(n + 2), "group": np.zeros(n + 2, dtype=np.intp),
             "hv": np.zeros((n, 12)), "hb": np.zeros((n, 3)), "tau": np.zeros(k),
             "p": np.zeros(n), "p_free": np.zeros(n), "n_roll": np.zeros(k), "f": np.zeros(k),
             "ends": np.zeros(2)}
        self.arrays = a
        self.c, self.s, self.eta_e, self.eta_t = a["c"], a["s"], a["eta_e"], a["eta_t"]
        self.w, self.yq, self.rho, self.d, self.om = a["w"], a["yq"], a["rho"], a["d"], a["om"]
        self.eta, self.nu, self.group, self.hv, self.hb = (a[key] for key in
                                                           ("eta", "nu", "group", "hv", "hb"))
        self.tau, self.p, self.p_free = a["tau"], a["p"], a["p_free"]
        self.n_roll, self.f, self.ends = a["n_roll"], a["f"], a["ends"]

    @cython.cfunc
    def _row(self, g: cython.Py_ssize_t, j: cython.Py_ssize_t, kind: cython.int) -> cython.void:
        """Row j of C, at group g: kind 0 the zero-force row K_g (p_g = 0: f_g - f_{g-1}, eqs
        34 and 33b), 1 n_{n-1} = 0 (eq 36's last row), 2 eq 35's last row."""
        w = cython.declare(cython.double[4])
        w[0] = w[1] = w[2] = w[3] = 0.0
        if kind == 0 and g < self.k:
            w[0], w[1] = self.s[g - 1] / self.l if g > 0 else 0.0, -2.0
            w[2], w[3] = -1.0 / self.l, self.c[g] / self.l
        elif kind == 0:  # the tail link: -f_{n-1}
            w[1] = -1.0
        elif kind == 1:
            w[0] = 1.0
        else:  # s n_{n-1} - tau_{n-1} - l f_{n-1}
            w[0], w[1], w[2] = self.s[g - 1], -self.l, -1.0
        self.w[j, 0], self.w[j, 1], self.w[j, 2], self.w[j, 3] = w[0], w[1], w[2], w[3]
        self.group[j] = g
        self.eta[j] = self.eta_e[g] if kind == 0 else self.eta_t[kind - 1]

    @cython.cfunc
    def _carry(self, g: cython.Py_ssize_t, M: cython.p_double, m: cython.Py_ssize_t,
               out: cython.p_double) -> cython.void:
        """out[:, j] = T_g M[:, j] for the first m columns of M (4 x 4, out 3 x 4, by rows):
        rows [Z_{g-1}; e_g] of a factor or a Gram carried to Z_g by eqs 33b-c."""
        j: cython.Py_ssize_t
        c_lo: cython.double = self.c[g - 1] if g > 0 else 0.0
        s_lo: cython.double = self.s[g - 1] if g > 0 else 0.0
        for j in range(m):
            out[j], out[4 + j] = _step(c_lo, s_lo, self.c[g], self.s[g], self.l, M[j], M[4 + j],
                                       M[8 + j], M[12 + j])
            out[8 + j] = M[12 + j]

    @cython.ccall
    def reduce(self, phi: cython.double[:]) -> cython.void:
        """c, s of the shape and the norms eta_e, eta_t of its rows, from the Gram G of
        [Z_{g-1}; e_g] carried from the head (G <- T_g G T_g^T)."""
        k: cython.Py_ssize_t = self.k
        j: cython.Py_ssize_t = self.n + 1  # a spare row
        cython.declare(g=cython.Py_ssize_t, a=cython.Py_ssize_t, b=cython.Py_ssize_t,
                       kind=cython.int, acc=cython.double)
        G = cython.declare(cython.double[16])
        A = cython.declare(cython.double[12])
        self.roll = False
        for g in range(k):
            self.c[g] = cos(phi[g])
            self.s[g] = sin(phi[g])
            self.roll = self.roll or self.s[g] != 0.0  # else the roll row vanishes
        for a in range(16):
            G[a] = 0.0
        for g in range(k + 1):
            G[15] = 1.0 if g < k else 0.0  # e_g, orthogonal to Z_{g-1}
            for kind in range(1 if g < k else 3):
                self._row(g, j, kind)
                acc = 0.0
                for a in range(4):
                    for b in range(4):
                        acc += self.w[j, a] * G[4 * a + b] * self.w[j, b]
                if kind == 0:
                    self.eta_e[g] = sqrt(acc)
                else:
                    self.eta_t[kind - 1] = sqrt(acc)
            if g < k:
                self._carry(g, G, 4, A)  # A = T G
                for a in range(3):
                    for b in range(4):
                        G[4 * b + a] = A[4 * a + b]
                self._carry(g, G, 3, A)  # T G T^T
                for a in range(3):
                    for b in range(3):
                        G[4 * a + b] = A[4 * a + b]
                    G[4 * a + 3] = G[12 + a] = 0.0

    @cython.cfunc
    def _orthogonalise(self, j: cython.Py_ssize_t, rhs: cython.double, Y: cython.p_double,
                       x: cython.p_double) -> cython.double:
        """Row j against the rows before it (the factor Y of what is left of [Z; e] beside
        them): its distance d[j] from them (returned), its new direction q_j (coordinates
        rho[j]; yq[j] = [Z; e] q_j), the solution's component om[j] along it; x (the state
        [Z; e] tau of the partial solution) and Y updated."""
        cython.declare(a=cython.Py_ssize_t, b=cython.Py_ssize_t, dist=cython.double)
        rho = cython.declare(cython.double[4])
        yq = cython.declare(cython.double[4])
        w = cython.declare(cython.double[4])
        acc: cython.double = rhs
        dist = 0.0
        for b in range(4):
            w[b] = self.w[j, b]
        for b in range(4):
            rho[b] = w[0] * Y[b] + w[1] * Y[4 + b] + w[2] * Y[8 + b] + w[3] * Y[12 + b]
            dist += rho[b] * rho[b]
        dist = sqrt(dist)
        self.d[j] = dist
        if dist == 0.0:
            return 0.0
        for a in range(4):
            rho[a] /= dist
            self.rho[j, a] = rho[a]
        for a in range(4):
            yq[a] = Y[4 * a] * rho[0] + Y[4 * a + 1] * rho[1] + Y[4 * a + 2] * rho[2] \
                + Y[4 * a + 3] * rho[3]
            self.yq[j, a] = yq[a]
            acc -= w[a] * x[a]
        acc /= dist
        self.om[j] = acc
        for a in range(4):
            x[a] += acc * yq[a]
            for b in range(4):
                Y[4 * a + b] -= yq[a] * rho[b]
        return dist

    @cython.cfunc
    def _compress(self, g: cython.Py_ssize_t, A: cython.p_double, Y: cython.p_double
                  ) -> cython.void:
        """Y[:3, :3] = L of A H = [L 0] (A 3 x 4, the factor carried to Z_g): LQ by Householder
        reflections from the right, kept in hv[g], hb[g] (the basis of Z_g: the last times H)."""
        cython.declare(r=cython.Py_ssize_t, q=cython.Py_ssize_t, m=cython.Py_ssize_t,
                       norm=cython.double, beta=cython.double, proj=cython.double)
        for r in range(3):
            norm = 0.0
            for m in range(r, 4):
                norm += A[4 * r + m] * A[4 * r + m]
            norm = sqrt(norm)
            self.hb[g, r] = 0.0
            for m in range(4):
                self.hv[g, 4 * r + m] = A[4 * r + m] if m >= r else 0.0
            if norm == 0.0:
                continue
            self.hv[g, 5 * r] += norm if A[5 * r] >= 0.0 else -norm
            beta = 0.0
            for m in range(r, 4):
                beta += self.hv[g, 4 * r + m] * self.hv[g, 4 * r + m]
            beta = 2.0 / beta
            self.hb[g, r] = beta
            for q in range(r, 3):
                proj = 0.0
                for m in range(r, 4):
                    proj += A[4 * q + m] * self.hv[g, 4 * r + m]
                proj *= beta
                for m in range(r, 4):
                    A[4 * q + m] -= proj * self.hv[g, 4 * r + m]
        for r in range(3):
            for m in range(3):
                Y[4 * r + m] = A[4 * r + m] if m <= r else 0.0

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
                       b=cython.Py_ssize_t, acc=cython.double, big=cython.double,
                       gn=cython.double, gf=cython.double, c_lo=cython.double,
                       s_lo=cython.double, dmax=cython.double, dmin=cython.double)
        Y = cython.declare(cython.double[16])
        A = cython.declare(cython.double[12])
        x = cython.declare(cython.double[4])
        gam = cython.declare(cython.double[4])
        bet = cython.declare(cython.double[4])
        for i in range(n):
            n_e += (not grounded[i]) or active[i]
        if n_e + 1 + self.roll > k:
            return False  # more zero forces than torques: least squares (SVD) decides
        for i in range(16):
            Y[i] = 0.0
        for i in range(4):
            x[i] = gam[i] = bet[i] = 0.0
        for g in range(n):  # forward: Gram-Schmidt of the rows of group g, then carry to Z_g
            for i in range(3):
                Y[4 * i + 3] = Y[12 + i] = 0.0
            Y[15] = 1.0 if g < k else 0.0
            x[3] = 0.0
            if (not grounded[g]) or active[g]:  # p_g = 0: K_g tau = m g
                self._row(g, r, 0)
                self._orthogonalise(r, self.mg, Y, x)
                r += 1
            if g < k:
                self._carry(g, Y, 4, A)
                self._compress(g, A, Y)
                x[0], x[1] = _step(self.c[g - 1] if g > 0 else 0.0,
                                   self.s[g - 1] if g > 0 else 0.0, self.c[g], self.s[g],
                                   self.l, x[0], x[1], x[2], x[3])
                x[2] = x[3]
        for i in range(2 - self.roll, 3):  # the tail rows (the roll row vanishes at phi = 0)
            self._row(k, r, i)
            self._orthogonalise(r, 0.0, Y, x)
            r += 1
        dmax, dmin = 0.0, 1e300
        for j in range(r):
            acc = self.d[j] / self.eta[j]  # the distance of unit row j: |R_jj| of unit rows
            dmax = acc if acc > dmax else dmax
            dmin = acc if acc < dmin else dmin
        if not dmin > RANK_TOL * dmax:
            return False  # rank-deficient: the SVD path flags the degenerate shape
        j = r - 1
        for g in range(n - 1, -1, -1):  # back: R nu = w by T_g^T; tau = Q w by the H_g
            if g < k:
                c_lo = self.c[g - 1] if g > 0 else 0.0
                s_lo = self.s[g - 1] if g > 0 else 0.0
                gn, gf = gam[0], gam[1]
                gam[3] = self.s[g] * gn + self.c[g] / self.l * gf + gam[2]
                gam[0] = c_lo * gn + s_lo / self.l * gf
                gam[1] = -gf
                gam[2] = -gf / self.l
                bet[3] = 0.0
                for b in range(2, -1, -1):  # coordinates in Z_g's basis -> [Z_{g-1}; e_g]'s
                    acc = 0.0
                    for i in range(4):
                        acc += self.hv[g, 4 * b + i] * bet[i]
                    for i in range(4):
                        bet[i] -= self.hb[g, b] * acc * self.hv[g, 4 * b + i]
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
        self.n_e, self.big = n_e, big
        return True

    @cython.cfunc
    def _batch(self, grounded: cython.uchar[:], active: cython.uchar[:]) -> cython.bint:
        """A guess from a KKT point that fails, every violation at once (the primal-dual
        active-set update): free each held link whose multiplier has the wrong sign, hold each
        free grounded link whose normal force is negative. False when that changes nothing."""
        cython.declare(i=cython.Py_ssize_t, j=cython.Py_ssize_t, changed=cython.bint)
        changed = False
        for j in range(self.n_e):
            i = self.group[j]
            if grounded[i] and self.nu[j] > 1e-9 * self.big:
                active[i] = 0
                changed = True
        for i in range(self.n):
            if grounded[i] and self.p_free[i] < -self.tol_p:
                active[i] = 1
                changed = True
        return changed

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
            if _it < BATCH_STEPS and self._batch(grounded, active):
                continue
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
