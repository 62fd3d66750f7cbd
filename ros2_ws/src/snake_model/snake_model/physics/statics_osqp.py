"""The fallback of the vertical equilibrium (eqs 34-36): the full QP in z = [n_roll, tau_hat,
f, p] for OSQP, with a sparsity pattern fixed for every shape and mask. It only guides the
active set; the exact KKT solve decides (OSQP alone was seen to flag feasible shapes
infeasible). osqp and scipy.sparse are imported when it is first built."""

from collections.abc import Iterator

import numpy as np

CM_REASON = "centre of mass outside the support polygon"


class OsqpEquilibrium:
    """A warm OSQP problem for one link count."""

    def __init__(self, n: int, l: float, mg: float) -> None:
        import osqp
        import scipy.sparse as sp

        self.n, self.l, self.mg = n, l, mg
        k, j = n - 1, np.arange(n - 1)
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

    def guesses(self, phi: np.ndarray, grounded: np.ndarray) -> Iterator[np.ndarray | str]:
        """Zero-force sets from OSQP at two accuracies; a str when OSQP finds the shape
        infeasible (then nothing more) and, last, why no guess was left."""
        import osqp

        self._set_data(phi, grounded)
        for eps, polish in ((1e-7, False), (1e-10, True)):
            self._prob.update_settings(eps_abs=eps, eps_rel=eps, polishing=polish)
            res = self._prob.solve(raise_error=False)
            if res.info.status_val == osqp.SolverStatus.OSQP_PRIMAL_INFEASIBLE:
                yield CM_REASON + " (OSQP)"
                return
            x = np.asarray(res.x)
            if np.all(np.isfinite(x)):
                yield grounded & (x[3 * self.n - 3:] < 1e-6 * self.mg)
        self._prob.update_settings(eps_abs=1e-7, eps_rel=1e-7, polishing=False)
        yield f"OSQP: {res.info.status}; no accurate KKT point"
