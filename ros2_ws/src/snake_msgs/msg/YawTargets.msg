# Serpenoid yaw-joint targets for one control step (paper eqs 54-55), at the step's start.
std_msgs/Header header   # stamp = simulation time of the step
uint64 step              # control step index k
string gait              # lateral_undulation | sidewinding | sinus_lifting
float64 alpha            # winding angle [rad]
float64 omega            # bending angular frequency v [rad/s]
float64 t_shape          # spatial frequency T (waves per body length)
float64 k_phi            # grounding threshold factor
float64 lift_phase       # lifting pattern: phase offset delta of the lifting wave [rad]
uint8 lift_windows 1     # lifting pattern: lifting windows per curvature wave m
                         # (lift_phase 0, lift_windows 1: the paper's criterion of the gait;
                         # snake_gait_controller.lifting_patterns)
float64 phase            # v t + phase offset of this step [rad]
float64[] phi            # n-1 joint angles [rad], joint 1 first
float64[] phi_dot        # n-1 joint rates [rad/s]
float64[] phi_ddot       # n-1 joint accelerations [rad/s^2]
float64[] phi_hold       # n-1 yaw angles of the posture held over the step, at its midpoint
                         # t + dt/2 [rad]: the shape of the step's equilibrium and mask
bool[] grounded          # n values, link 1 (head) first: the grounding mask of the step
                         # (paper sec V.A-B, or the lifting pattern above), read off phi_hold;
                         # the torque node solves the equilibrium for it
float64 time             # t_k, the step's start [s] (exact; header.stamp is rounded to 1 ns)
float64 dt               # length of the step [s]: t_{k+1} - t_k; 0 for the closing target
bool last                # the closing target of a run of given duration: t_k = duration,
                         # no step follows (the simulator integrates up to it and stops)
