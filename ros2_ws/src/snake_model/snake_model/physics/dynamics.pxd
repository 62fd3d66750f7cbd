# C declarations of dynamics.py's Dynamics, so that the integrator calls its kernels directly.
cdef class Dynamics:
    cdef Py_ssize_t n
    cdef double m, l, J
    cdef int law  # friction.VISCOUS or friction.COULOMB, fixed at construction
    cdef double inv_eps  # 1 / Coulomb's slip speed epsilon
    cdef double[::1] s, c, w, X, Y, Fx, Fy, T, kx, ky, h, v, u  # contiguous: unit stride
    cdef double[:, ::1] cols

    cdef void _angles(self, double[:] q)
    cdef void _jacobian(self, double[:] v)
    cdef void _transpose(self, double[::1] Fx, double[::1] Fy, double[::1] T, double[:] out)
    cdef void _inertia_times(self, double[::1] v, double[:] out)
    cdef void _coriolis_friction(self, double[:] q_dot, double[:] c_x, double[:] c_y,
                                 double[:] c_theta, double[:] W_out, double[:] C_out)
    cdef void _base_columns(self)
    cdef void _solve_base(self, double rhs0, double rhs1, double rhs2, double[:] w_ddot)
    cdef void _computed_torque(self, double[:] Hu, double[:] h, double[:] w_ddot,
                               double[:] tau)
    cpdef void closed_loop(self, double[:, :] y, double[:] phi_ref, double[:] phi_dot_ref,
                           double[:] phi_ddot_ref, double k_p, double k_d, double[:, :] c_x,
                           double[:, :] c_y, double[:, :] c_theta, double[:, :] dy,
                           double[:, :] tau)
    cpdef void terms(self, double[:] q, double[:] q_dot, double[:] c_x, double[:] c_y,
                     double[:] c_theta, double[:, :] H, double[:] W_vec, double[:] C_vec)
    cpdef void torque_from_matrix(self, double[:, :] H, double[:] h, double[:] u,
                                  double[:] w_ddot, double[:] tau)
    cpdef void base_rate_at_rest(self, double[:] q, double[:] phi_dot, double[:] w_dot)
