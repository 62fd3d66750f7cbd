# cython: boundscheck=False, wraparound=False, cdivision=True
"""The compiled common case of the vertical equilibrium (eqs 33-40): the exact KKT solve of a
zero-force set (statics_chain.ChainQR, O(n)), its KKT test, and the primal active-set steps.
Compiled by Cython at set-up (pure-Python mode: it also runs as plain Python). statics.py
holds the API and the rare paths (SVD, LDP, OSQP). C declarations: statics_kkt.pxd."""

import cython
import numpy as np
from cython.cimports.libc.math import fabs

if cython.compiled:  # the C interface of statics_chain (statics_chain.pxd)
    from cython.cimports.snake_model.physics.statics_chain import ChainQR, residual, walk
else:
    from snake_model.physics.statics_chain import ChainQR, residual, walk
COMPILED: bool = cython.compiled
BATCH_STEPS = cython.declare(cython.int, 4)  # first steps of refine: every violation at once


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
class ChainEquilibrium(ChainQR):
    """The exact KKT solve of one shape's zero-force set and its KKT test: the compiled common
    case of EquilibriumSolver."""

    def __init__(self, n: int, l: float, mg: float, tol_p: float, tol_res: float) -> None:
        ChainQR.__init__(self, n, l, mg)
        self.tol_p, self.tol_res = tol_p, tol_res

    @cython.ccall
    def kkt(self, grounded: cython.uchar[:], active: cython.uchar[:]) -> cython.bint:
        """Minimum-norm tau for the zero-force set ~grounded | active (ChainQR.solve; False
        when that hands the SVD the system), then n_roll, f, p (eq 33 walked) and the KKT
        flags: ok_r (residual), ok_p (p >= 0 on the free grounded links, worst_p the most
        negative), ok_d (the multipliers of the held ones, worst_d the worst)."""
        n: cython.Py_ssize_t = self.n
        cython.declare(g=cython.Py_ssize_t, i=cython.Py_ssize_t, j=cython.Py_ssize_t,
                       acc=cython.double, big=cython.double)
        if not self.solve(grounded, active):
            return False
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
        for j in range(self.r):
            big = fabs(self.nu[j]) if fabs(self.nu[j]) > big else big
        self.worst_d = -1
        acc = -1e308 * 10.0
        for j in range(self.n_e):  # multiplier of p_g >= 0 (active grounded g) is -nu_j / norm_j
            g = self.group[j]  # the link
            if grounded[g] and self.nu[j] > acc:
                acc = self.nu[j]
                self.worst_d = g
            elif self.worst_d < 0 and acc == -1e308 * 10.0:
                self.worst_d = g
        self.ok_d = self.n_e == 0 or acc <= 1e-9 * big
        self.big = big
        return True

    @cython.ccall
    def matrices(self, N: cython.double[:, :], F: cython.double[:, :], K: cython.double[:, :],
                 tail: cython.double[:, :]) -> cython.void:
        """The reduced matrices of the last shape: n_roll = N tau, f = F tau, p = m g - K tau
        and the tail rows, by walk of each unit tau. O(n^2): for the rare paths only."""
        cython.declare(i=cython.Py_ssize_t, j=cython.Py_ssize_t)
        unit_ = np.zeros(self.k)
        p_ = np.zeros(self.n)
        unit: cython.double[:] = unit_
        p: cython.double[:] = p_
        for j in range(self.k):
            unit[j] = 1.0
            walk(self.c, self.s, unit, 0.0, self.l, N[:, j], F[:, j], p, tail[:, j])
            unit[j] = 0.0
            for i in range(self.n):
                K[i, j] = -p[i]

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
        negative normal force or dropping the worst multiplier (active_step; the first
        BATCH_STEPS may change every violation at once, a guess the later steps finish): 1 at a
        KKT point (the optimum), 0 when none is met within ``steps``, -1 when a step needs the
        SVD."""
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
