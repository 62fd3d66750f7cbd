# C declarations of statics_kkt.py's ChainEquilibrium (attributes and kernel signatures).
cdef class ChainEquilibrium:
    cdef Py_ssize_t n, k, n_e
    cdef double l, mg, tol_p, tol_res, big
    cdef bint roll
    cdef double[::1] c, s, eta_e, eta_t, d, om, eta, nu, tau, p, p_free, n_roll, f, ends
    cdef double[:, ::1] w, yq, rho, hv, hb
    cdef Py_ssize_t[::1] group
    cdef readonly dict arrays
    cdef readonly bint ok_r, ok_p, ok_d
    cdef readonly Py_ssize_t worst_p, worst_d

    cdef void _row(self, Py_ssize_t g, Py_ssize_t j, int kind)
    cdef void _carry(self, Py_ssize_t g, double* M, Py_ssize_t m, double* out)
    cpdef void reduce(self, double[:] phi)
    cdef double _orthogonalise(self, Py_ssize_t j, double rhs, double* Y, double* x)
    cdef void _compress(self, Py_ssize_t g, double* A, double* Y)
    cdef bint _batch(self, unsigned char[:] grounded, unsigned char[:] active)
    cpdef bint kkt(self, unsigned char[:] grounded, unsigned char[:] active)
    cpdef int refine(self, unsigned char[:] grounded, unsigned char[:] active, Py_ssize_t steps)
    cpdef Py_ssize_t solve_path(self, double[:, :] phi, unsigned char[:] grounded,
                                unsigned char[:] active, Py_ssize_t steps, double[:, :] p,
                                double[:, :] tau_hat)
