"""The convex solve of the set-valued Coulomb step (eq L1, docs/model.md "The epsilon -> 0
limit") in three unknowns, compiled by Cython at set-up (pure-Python mode: as plain Python it
is the same method, slowly).

    min_x  1/2 x.A x + b.x + sum_j w_j |g_j.x + a_j|        (A SPD 3x3, g (m, 3))

by a primal active-set method (implicit.l1_qp documents it): on a face (the working set S of
components held at zero slip, the others' signs fixed) one KKT solve of at most 6 unknowns
(Gaussian elimination, partial pivoting); a ratio test stops at the first kink crossed (that
component joins S where its row is independent of S's); at a face's minimiser the component of
S whose multiplier exceeds its bound is released. The slips are perturbed by ``perturb`` in a
fixed pattern (no more than three kinks through a point), and the last face is solved
unperturbed.
"""

import cython
import numpy as np

if cython.compiled:
    from cython.cimports.libc.math import sin, sqrt
else:
    from math import sin, sqrt
COMPILED: bool = cython.compiled
BIG: float = 1e300


@cython.cfunc
@cython.boundscheck(False)
@cython.wraparound(False)
def _kkt(A: cython.double[:, ::1], c: cython.double[::1], g: cython.double[:, ::1],
         a: cython.double[::1], S: cython.Py_ssize_t[::1], k: cython.Py_ssize_t,
         M: cython.double[:, ::1], out: cython.double[::1]) -> cython.bint:
    """[A g_S^T; g_S 0] [x; mu] = [-c; -a_S] into out[:3 + k]; False if singular."""
    n: cython.Py_ssize_t = 3 + k
    i: cython.Py_ssize_t
    j: cython.Py_ssize_t
    r: cython.Py_ssize_t
    p: cython.Py_ssize_t
    big: cython.double
    f: cython.double
    t: cython.double
    for i in range(n):
        for j in range(n + 1):
            M[i, j] = 0.0
    for i in range(3):
        for j in range(3):
            M[i, j] = A[i, j]
        M[i, n] = -c[i]
    for r in range(k):
        for j in range(3):
            M[3 + r, j] = g[S[r], j]
            M[j, 3 + r] = g[S[r], j]
        M[3 + r, n] = -a[S[r]]
    for i in range(n):
        p = i
        big = abs(M[i, i])
        for r in range(i + 1, n):
            if abs(M[r, i]) > big:
                big = abs(M[r, i])
                p = r
        if big == 0.0:
            return False
        if p != i:
            for j in range(n + 1):
                t = M[i, j]
                M[i, j] = M[p, j]
                M[p, j] = t
        for r in range(i + 1, n):
            f = M[r, i] / M[i, i]
            if f != 0.0:
                for j in range(i, n + 1):
                    M[r, j] -= f * M[i, j]
    for i in range(n - 1, -1, -1):
        t = M[i, n]
        for j in range(i + 1, n):
            t -= M[i, j] * out[j]
        out[i] = t / M[i, i]
    return True


@cython.cfunc
@cython.inline
def _cross_norm(u0: cython.double, u1: cython.double, u2: cython.double, v0: cython.double,
                v1: cython.double, v2: cython.double) -> cython.double:
    return sqrt((u1 * v2 - u2 * v1) ** 2 + (u2 * v0 - u0 * v2) ** 2
                + (u0 * v1 - u1 * v0) ** 2)


@cython.ccall
@cython.boundscheck(False)
@cython.wraparound(False)
def solve(A: cython.double[:, ::1], b: cython.double[::1], g: cython.double[:, ::1],
          a0: cython.double[::1], w: cython.double[::1], x: cython.double[::1],
          S: cython.Py_ssize_t[::1], k_start: cython.Py_ssize_t, perturb: cython.double,
          active_max: cython.Py_ssize_t) -> cython.Py_ssize_t:
    """The minimiser into x (3,), from x; S (3,) the working set, its first k_start entries a
    warm start, on return the final set padded with -1. Returns the iterations, active_max
    where the method did not finish."""
    m: cython.Py_ssize_t = g.shape[0]
    a = np.empty(m)
    s = np.empty(m)
    sigma = np.empty(m)
    gs = np.empty(m)
    free = np.ones(m, dtype=np.uint8)
    av: cython.double[::1] = a
    sv: cython.double[::1] = s
    sg: cython.double[::1] = sigma
    gv: cython.double[::1] = gs
    fr: cython.uchar[::1] = free
    c = np.empty(3)
    cv: cython.double[::1] = c
    Mb = np.empty((6, 7))
    M: cython.double[:, ::1] = Mb
    ob = np.empty(6)
    out: cython.double[::1] = ob
    step = np.empty(3)
    st: cython.double[::1] = step
    j: cython.Py_ssize_t
    i: cython.Py_ssize_t
    r: cython.Py_ssize_t
    k: cython.Py_ssize_t = k_start
    it: cython.Py_ssize_t
    jmin: cython.Py_ssize_t
    t: cython.double
    tmin: cython.double
    gmax: cython.double = 0.0
    xmax: cython.double = 0.0
    wmax: cython.double = 0.0
    scale: cython.double
    tiny: cython.double
    over: cython.double
    worst: cython.double
    n0: cython.double
    n1: cython.double
    n2: cython.double
    nn: cython.double
    gn: cython.double
    off: cython.double
    u0: cython.double = 0.0
    u1: cython.double = 0.0
    u2: cython.double = 0.0
    indep: cython.bint
    consistent: cython.bint
    for j in range(m):
        av[j] = a0[j] + perturb * sin(1.0 + 2.399963 * j)
        sv[j] = g[j, 0] * x[0] + g[j, 1] * x[1] + g[j, 2] * x[2] + av[j]
        sg[j] = 1.0 if sv[j] >= 0.0 else -1.0
        wmax = max(wmax, w[j])
        for i in range(3):
            gmax = max(gmax, abs(g[j, i]))
    for i in range(3):
        xmax = max(xmax, abs(x[i]))
    scale = 1.0 + gmax * (1.0 + xmax)
    tiny = 1e-15 * scale
    for r in range(k):
        fr[S[r]] = 0
    for it in range(1, active_max + 1):
        for i in range(3):
            cv[i] = b[i]
        for j in range(m):
            if fr[j]:
                for i in range(3):
                    cv[i] += w[j] * sg[j] * g[j, i]
        if not _kkt(A, cv, g, av, S, k, M, out):
            return active_max
        for i in range(3):
            st[i] = out[i] - x[i]
        # the span of S's rows, for the rows that cannot move on the face
        if k == 1:
            nn = sqrt(g[S[0], 0] ** 2 + g[S[0], 1] ** 2 + g[S[0], 2] ** 2)
            u0, u1, u2 = g[S[0], 0] / nn, g[S[0], 1] / nn, g[S[0], 2] / nn
        elif k == 2:
            n0 = g[S[0], 1] * g[S[1], 2] - g[S[0], 2] * g[S[1], 1]
            n1 = g[S[0], 2] * g[S[1], 0] - g[S[0], 0] * g[S[1], 2]
            n2 = g[S[0], 0] * g[S[1], 1] - g[S[0], 1] * g[S[1], 0]
            nn = sqrt(n0 * n0 + n1 * n1 + n2 * n2)
            u0, u1, u2 = n0 / nn, n1 / nn, n2 / nn
        jmin = -1
        tmin = BIG
        for j in range(m):
            gv[j] = g[j, 0] * st[0] + g[j, 1] * st[1] + g[j, 2] * st[2]
            if not fr[j] or sg[j] * gv[j] >= -tiny or k == 3:
                continue
            gn = sqrt(g[j, 0] ** 2 + g[j, 1] ** 2 + g[j, 2] ** 2)
            if k == 1:
                off = _cross_norm(g[j, 0], g[j, 1], g[j, 2], u0, u1, u2)
                if off <= 1e-9 * gn:
                    continue
            elif k == 2:
                off = abs(g[j, 0] * u0 + g[j, 1] * u1 + g[j, 2] * u2)
                if off <= 1e-9 * gn:
                    continue
            t = max(sg[j] * sv[j], 0.0) / -(sg[j] * gv[j])
            if t < tmin:
                tmin = t
                jmin = j
        if jmin >= 0 and tmin < 1.0:
            for i in range(3):
                x[i] += tmin * st[i]
            for j in range(m):
                sv[j] = g[j, 0] * x[0] + g[j, 1] * x[1] + g[j, 2] * x[2] + av[j]
            j = jmin
            indep = False
            if k == 0:
                indep = sqrt(g[j, 0] ** 2 + g[j, 1] ** 2 + g[j, 2] ** 2) > 1e-12 * scale
            elif k == 1:
                indep = _cross_norm(g[j, 0], g[j, 1], g[j, 2], g[S[0], 0], g[S[0], 1],
                                    g[S[0], 2]) > 1e-12 * scale * max(
                    sqrt(g[j, 0] ** 2 + g[j, 1] ** 2 + g[j, 2] ** 2),
                    sqrt(g[S[0], 0] ** 2 + g[S[0], 1] ** 2 + g[S[0], 2] ** 2))
            elif k == 2:
                indep = abs(g[j, 0] * u0 + g[j, 1] * u1 + g[j, 2] * u2) > 1e-12 * scale
            if indep:
                S[k] = j
                k += 1
                fr[j] = 0
            else:
                sg[j] = -sg[j]
            continue
        for i in range(3):
            x[i] = out[i]
        for j in range(m):
            sv[j] = g[j, 0] * x[0] + g[j, 1] * x[1] + g[j, 2] * x[2] + av[j]
        worst = -BIG
        r = -1
        for i in range(k):
            over = abs(out[3 + i]) - w[S[i]]
            if over > worst:
                worst = over
                r = i
        if k == 0 or worst <= 1e-12 * (1.0 + wmax):
            # the face of the perturbed problem, solved unperturbed: the exact minimiser
            # where the free slips keep their signs on it
            if _kkt(A, cv, g, a0, S, k, M, out):
                consistent = True
                for j in range(m):
                    if fr[j] and sg[j] * (g[j, 0] * out[0] + g[j, 1] * out[1]
                                          + g[j, 2] * out[2] + a0[j]) < -perturb:
                        consistent = False
                        break
                if consistent:
                    for i in range(3):
                        x[i] = out[i]
            for i in range(k, 3):
                S[i] = -1
            return it
        sg[S[r]] = 1.0 if out[3 + r] > 0.0 else -1.0
        fr[S[r]] = 1
        for i in range(r, k - 1):
            S[i] = S[i + 1]
        k -= 1
    for i in range(k, 3):
        S[i] = -1
    return active_max
