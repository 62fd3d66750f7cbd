# Energy consumed so far (paper eqs 41-42) and the locomotion figures (eq 56).
std_msgs/Header header        # stamp = simulation time
uint64 step                   # control step index k
float64[] e_yaw               # n-1 cumulative yaw-joint energies [J]
float64[] e_pitch             # n-1 cumulative pitch-joint energies [J]
float64 e_yaw_total           # [J]
float64 e_pitch_total         # [J]
float64 e_total               # [J]
geometry_msgs/Vector3 cm_displacement   # CM(t) - CM(0) [m]
float64 distance              # |CM(t) - CM(0)| [m]
float64 speed                 # distance / elapsed time [m/s]
float64 efficiency            # distance / e_total [m/J]
