# Vertical quasi-static equilibrium of one commanded shape (paper eqs 33-40).
uint8 STATUS_SOLVED=0
uint8 STATUS_INFEASIBLE=1
std_msgs/Header header   # stamp = simulation time of the step it was solved for
uint64 step              # control step index k
uint8 status             # STATUS_SOLVED or STATUS_INFEASIBLE
string reason            # why infeasible; empty when solved
float64[] phi            # n-1 yaw angles of the shape solved [rad]
bool[] grounded          # n values, the grounding mask solved for
float64[] tau_hat        # n-1 pitch torques [N m]; empty when infeasible
float64[] n_roll         # n-1 roll constraint torques [N m]; empty when infeasible
float64[] f              # n-1 vertical joint forces [N]; empty when infeasible
float64[] p              # n predicted normal forces [N]; empty when infeasible
float64 solve_time       # wall time of the solve [s]
