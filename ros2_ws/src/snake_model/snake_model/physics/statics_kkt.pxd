# C declarations of statics_kkt.py's ChainEquilibrium (attributes and kernel signatures).
from snake_model.physics.statics_chain cimport ChainQR


cdef class ChainEquilibrium(ChainQR):
    cdef double tol_p, tol_res, big
    cdef readonly bint ok_r, ok_p, ok_d
    cdef readonly Py_ssize_t worst_p, worst_d

    cpdef bint kkt(self, unsigned char[:] grounded, unsigned char[:] active)
    cpdef void matrices(self, double[:, :] N, double[:, :] F, double[:, :] K, double[:, :] tail)
    cdef bint _batch(self, unsigned char[:] grounded, unsigned char[:] active)
    cpdef int refine(self, unsigned char[:] grounded, unsigned char[:] active, Py_ssize_t steps)
    cpdef Py_ssize_t solve_path(self, double[:, :] phi, unsigned char[:] grounded,
                                unsigned char[:] active, Py_ssize_t steps, double[:, :] p,
                                double[:, :] tau_hat)
