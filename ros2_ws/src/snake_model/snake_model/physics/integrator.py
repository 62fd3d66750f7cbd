"""The one integration loop: classical fourth-order Runge-Kutta on equal sub-steps, shared by the
offline engine and the simulator node. Compiled by Cython at set-up (pure-Python mode).

The stage data (the joint reference and the friction of each RK4 stage time) is worked out by
the caller before the loop; the loop itself only calls the compiled closed-loop dynamics.
"""

import cython
import numpy as np

if cython.compiled:  # the kernels' C interface (dynamics.pxd): direct calls, no Python
    from cython.cimports.snake_model.physics.dynamics import Dynamics
else:
    from snake_model.physics.dynamics import Dynamics
COMPILED: bool = cython.compiled


@cython.ccall
@cython.boundscheck(False)
@cython.wraparound(False)
def rk4_steps(dyn: Dynamics, y: cython.double[:, :], h: cython.double, steps: cython.Py_ssize_t,
              refs: cython.double[:, :, :], stage: cython.Py_ssize_t[:, :],
              k_p: cython.double, k_d: cython.double, c_x: cython.double[:, :, :],
              c_y: cython.double[:, :, :], c_theta: cython.double[:, :, :],
              taus: cython.double[:, :, :, :], rates: cython.double[:, :, :, :],
              states: cython.double[:, :, :]) -> cython.void:
    """``steps`` RK4 steps of length h from the states y (B, 2n+4), updated in place.

    Stage j of step i (times t_i, t_i + h/2, t_i + h/2, t_i + h) tracks the reference
    refs[stage[i, j]] = (phi, phi_dot, phi_ddot) with the friction c_x[..] of that stage (or of
    row 0 when the friction arrays hold one row: contact held over the steps). The yaw torques
    and the joint rates of every stage go to taus[i, j], rates[i, j] (for the energy integrals,
    eq 41); the states at the start of each step to states[i] when it has rows.
    """
    B: cython.Py_ssize_t = y.shape[0]
    ny: cython.Py_ssize_t = y.shape[1]
    k: cython.Py_ssize_t = taus.shape[3]
    i: cython.Py_ssize_t
    j: cython.Py_ssize_t
    b: cython.Py_ssize_t
    m: cython.Py_ssize_t
    s: cython.Py_ssize_t
    cs: cython.Py_ssize_t
    w: cython.double
    held: cython.bint = c_x.shape[0] == 1
    record: cython.bint = states.shape[0] > 0
    k_all = np.zeros((4, B, ny))
    y_st = np.zeros((B, ny))
    ks: cython.double[:, :, :] = k_all
    ys: cython.double[:, :] = y_st
    for i in range(steps):
        if record:
            states[i, :, :] = y
        for j in range(4):
            w = 0.0 if j == 0 else (h if j == 3 else 0.5 * h)
            for b in range(B):
                for m in range(ny):
                    ys[b, m] = y[b, m] + w * ks[j - 1, b, m] if j > 0 else y[b, m]
            s = stage[i, j]
            cs = 0 if held else s
            dyn.closed_loop(ys, refs[s, 0], refs[s, 1], refs[s, 2], k_p, k_d, c_x[cs], c_y[cs],
                            c_theta[cs], ks[j], taus[i, j])
            for b in range(B):
                for m in range(k):
                    rates[i, j, b, m] = ys[b, ny // 2 + 3 + m]
        for b in range(B):
            for m in range(ny):
                y[b, m] += h / 6.0 * (ks[0, b, m] + 2.0 * ks[1, b, m] + 2.0 * ks[2, b, m]
                                      + ks[3, b, m])


def rk4_weights(values: np.ndarray, h: float) -> np.ndarray:
    """Integral over the steps of a quantity known at every RK4 stage, values (steps, 4, ...):
    the same quadrature RK4 gives a state that obeys d/dt e = value (h/6 (1, 2, 2, 1))."""
    return h / 6.0 * (values[:, 0] + 2.0 * values[:, 1] + 2.0 * values[:, 2]
                      + values[:, 3]).sum(axis=0)
