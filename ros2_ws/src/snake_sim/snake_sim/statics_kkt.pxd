# C declarations of statics_kkt.py's ChainEquilibrium (attributes and kernel signatures).
cdef class ChainEquilibrium:
    cdef Py_ssize_t n, k
    cdef double l, mg, tol_p, tol_res
    cdef bint roll
    cdef double[:] c, s, eta_e, eta_t, x, d, om, eta, nu, tau, p, p_free, n_roll, f, ends
    cdef double[:, :] G, Y, A, w, yq, rho, hb
    cdef double[:, :, :] hv
    cdef Py_ssize_t[:] group
    cdef readonly dict arrays
    cdef readonly bint ok_r, ok_p, ok_d
    cdef readonly Py_ssize_t worst_p, worst_d

    cdef void _row(self, Py_ssize_t g, double[:] w)
    cdef void _advance(self, double[:, :] M, Py_ssize_t g, Py_ssize_t m, double[:, :] out)
    cpdef void reduce(self, double[:] phi)
    cdef double _orthogonalise(self, Py_ssize_t j, double rhs)
    cdef void _compress(self, Py_ssize_t g)
    cpdef bint kkt(self, unsigned char[:] grounded, unsigned char[:] active)
    cpdef int refine(self, unsigned char[:] grounded, unsigned char[:] active, Py_ssize_t steps)
    cpdef Py_ssize_t solve_path(self, double[:, :] phi, unsigned char[:] grounded,
                                unsigned char[:] active, Py_ssize_t steps, double[:, :] p,
                                double[:, :] tau_hat)
