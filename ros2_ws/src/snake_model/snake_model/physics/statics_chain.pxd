# C declarations of statics_chain.py (the kernels statics_kkt.py calls directly).
cpdef void walk(double[:] c, double[:] s, double[:] tau, double mg, double l, double[:] n_roll,
                double[:] f, double[:] p, double[:] ends)
cpdef double residual(double[:] c, double[:] s, unsigned char[:] grounded, double[:] n_roll,
                      double[:] tau, double[:] f, double[:] p, double mg, double l)

cdef class ChainQR:
    cdef Py_ssize_t n, k, n_e, r
    cdef double l, mg
    cdef bint roll
    cdef double[::1] c, s, eta_e, eta_t, d, om, eta, nu, tau, p, p_free, n_roll, f, ends
    cdef double[:, ::1] w, yq, rho, hv, hb
    cdef Py_ssize_t[::1] group
    cdef readonly dict arrays

    cdef void _row(self, Py_ssize_t g, Py_ssize_t j, int kind)
    cdef void _carry(self, Py_ssize_t g, double* M, Py_ssize_t m, double* out)
    cpdef void reduce(self, double[:] phi)
    cdef double _orthogonalise(self, Py_ssize_t j, double rhs, double* Y, double* x)
    cdef void _compress(self, Py_ssize_t g, double* A, double* Y)
    cdef void _rotate(self, Py_ssize_t g, double* Y)
    cpdef bint solve(self, unsigned char[:] grounded, unsigned char[:] active)
