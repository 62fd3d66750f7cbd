# cython: boundscheck=False, wraparound=False, cdivision=True
"""The vertical equilibrium's linear algebra in O(n) (eqs 33-40): eq 33 walked from the head
(`walk`), its residual, and the exact minimum-norm solve of C tau = d for a zero-force set by a
QR of C^T taken row by row along the chain (`ChainQR`; docs/model.md, "Equilibrium").
Compiled by Cython at set-up (pure-Python mode: it also runs as plain Python); statics_kkt.py
adds the KKT test and the active-set steps. C declarations: statics_chain.pxd."""

import cython
import numpy as np
from cython.cimports.libc.math import cos, fabs, sin, sqrt

COMPILED: bool = cython.compiled
RANK_TOL = cython.declare(cython.double, 1e-10)  # a unit row this close to those before it


@cython.cfunc
@cython.inline
def _step(c_lo: cython.double, s_lo: cython.double, c_hi: cython.double, s_hi: cython.double,
          l: cython.double, n_lo: cython.double, f_lo: cython.double, t_lo: cython.double,
          t_hi: cython.double) -> tuple[cython.double, cython.double]:
    """n_i and f_i of link i's eqs 33c and 33b from joint i-1 (lo) and tau_i (hi)."""
    return c_lo * n_lo + s_hi * t_hi, (s_lo * n_lo + c_hi * t_hi - t_lo) / l - f_lo  # eq 33c, b


@cython.cfunc
@cython.inline
def _givens(a: cython.double, b: cython.double) -> tuple[cython.double, cython.double,
                                                         cython.double]:
    """c, s, r of the rotation (c a + s b, -s a + c b) = (r, 0)."""
    r: cython.double = sqrt(a * a + b * b)
    return (1.0, 0.0, 0.0) if r == 0.0 else (a / r, b / r, r)


@cython.cfunc
@cython.inline
def _turn(x: cython.p_double, p: cython.int, q: cython.int, c: cython.double,
          s: cython.double) -> cython.void:
    """x <- G x for the rotation G of columns p, q that _givens gave (c, s)."""
    x[p], x[q] = c * x[p] - s * x[q], s * x[p] + c * x[q]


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


@cython.cclass
class ChainQR:
    """The rows C tau = d of one shape and a zero-force set, solved for the minimum-norm tau
    and the multipliers nu (tau = C^T nu) by the recursion of docs/model.md. Row j of C (the
    zero-force rows from the head, then the tail rows) is w[j] . [Z_{g-1}; e_g] at group
    g = group[j] (group n-1: [Z_{n-2}; 0]), eta[j] its norm."""

    def __init__(self, n: int, l: float, mg: float) -> None:
        k = n - 1
        self.n, self.k, self.l, self.mg = n, k, l, mg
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
        c_hi: cython.double = self.c[g]
        s_hi: cython.double = self.s[g]
        for j in range(m):
            out[j], out[4 + j] = _step(c_lo, s_lo, c_hi, s_hi, self.l, M[j], M[4 + j], M[8 + j],
                                       M[12 + j])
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
        v = cython.declare(cython.double[4])
        for r in range(3):
            norm = 0.0
            for m in range(4):
                v[m] = A[4 * r + m] if m >= r else 0.0
                norm += v[m] * v[m]
            norm = sqrt(norm)
            beta = 0.0
            if norm > 0.0:
                beta = 1.0 / (norm * (norm + fabs(v[r])))  # 2 / |v|^2
                v[r] += norm if v[r] >= 0.0 else -norm
                for q in range(r, 3):
                    proj = 0.0
                    for m in range(r, 4):
                        proj += A[4 * q + m] * v[m]
                    proj *= beta
                    for m in range(r, 4):
                        A[4 * q + m] -= proj * v[m]
            for m in range(4):
                self.hv[g, 4 * r + m] = v[m]
            self.hb[g, r] = beta
        for r in range(3):
            for m in range(3):
                Y[4 * r + m] = A[4 * r + m] if m <= r else 0.0

    @cython.cfunc
    def _rotate(self, g: cython.Py_ssize_t, Y: cython.p_double) -> cython.void:
        """_compress for a group without rows, where A = T_g diag(L, 1) keeps the sparsity of
        the lower-triangular L: four Givens rotations (kept in hv[g], hb[g, 0] = -1)."""
        cython.declare(c1=cython.double, s1=cython.double, c2=cython.double, s2=cython.double,
                       c3=cython.double, s3=cython.double, c4=cython.double, s4=cython.double,
                       a0=cython.double, f0=cython.double, f1=cython.double, f2=cython.double,
                       f3=cython.double, t0=cython.double, t1=cython.double, t2=cython.double,
                       t3=cython.double)
        c_lo: cython.double = self.c[g - 1] if g > 0 else 0.0
        s_lo: cython.double = self.s[g - 1] if g > 0 else 0.0
        f0 = s_lo / self.l * Y[0] - Y[4] - Y[8] / self.l  # the rows of A (eqs 33b-c)
        f1, f2, f3 = -Y[5] - Y[9] / self.l, -Y[10] / self.l, self.c[g] / self.l
        c1, s1, a0 = _givens(c_lo * Y[0], self.s[g])  # columns 0, 3: row n_g
        f0, f3 = c1 * f0 + s1 * f3, c1 * f3 - s1 * f0
        t0, t3 = s1, c1
        c2, s2, f2 = _givens(f2, f3)  # columns 2, 3: row f_g
        t2, t3 = s2 * t3, c2 * t3
        c3, s3, f1 = _givens(f1, f2)  # columns 1, 2
        t1, t2 = s3 * t2, c3 * t2
        c4, s4, t2 = _givens(t2, t3)  # columns 2, 3: row tau_g
        Y[0], Y[1], Y[2] = a0, 0.0, 0.0
        Y[4], Y[5], Y[6] = f0, f1, 0.0
        Y[8], Y[9], Y[10] = t0, t1, t2
        self.hv[g, 0], self.hv[g, 1], self.hv[g, 2], self.hv[g, 3] = c1, s1, c2, s2
        self.hv[g, 4], self.hv[g, 5], self.hv[g, 6], self.hv[g, 7] = c3, s3, c4, s4
        self.hb[g, 0] = -1.0

    @cython.ccall
    def solve(self, grounded: cython.uchar[:], active: cython.uchar[:]) -> cython.bint:
        """Minimum-norm tau for the zero-force set ~grounded | active: C tau = d (p = 0 there,
        the tail rows). False when C is rank-deficient (a unit row within RANK_TOL of the rows
        before it) or has more rows than columns (then the SVD decides); else tau, the
        multipliers nu of the unit rows (n_e of them zero-force rows first) are set."""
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
            elif g < k:
                self._rotate(g, Y)
            if g < k:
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
        self.n_e, self.r = n_e, r
        if n_e == 0:  # only the tail rows, d = 0: tau = 0, nu = 0 (what the back pass gives)
            for i in range(k):
                self.tau[i] = 0.0
            for j in range(r):
                self.nu[j] = 0.0
            return True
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
                if self.hb[g, 0] < 0.0:  # _rotate's rotations, the last first
                    _turn(bet, 2, 3, self.hv[g, 6], self.hv[g, 7])
                    _turn(bet, 1, 2, self.hv[g, 4], self.hv[g, 5])
                    _turn(bet, 2, 3, self.hv[g, 2], self.hv[g, 3])
                    _turn(bet, 0, 3, self.hv[g, 0], self.hv[g, 1])
                for b in range(2 if self.hb[g, 0] >= 0.0 else -1, -1, -1):  # reflections
                    acc = 0.0
                    for i in range(4):
                        acc += self.hv[g, 4 * b + i] * bet[i]
                    acc *= self.hb[g, b]
                    for i in range(4):
                        bet[i] -= acc * self.hv[g, 4 * b + i]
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
        return True
