# Normal forces the simulator applies during one control step.
std_msgs/Header header   # stamp = simulation time of the step
uint64 step              # control step index k
float64[] p              # n normal forces [N], 0 for lifted links
bool[] grounded          # n values: links that carry friction
bool fallback            # true while valid pitch torques are missing: all links grounded
float64 c_xo             # friction environment in use (echo of the simulator's parameters):
float64 c_yo             # along/across coefficients, [s/m] viscous, friction coefficients coulomb
string friction          # its law: viscous (the paper's) or coulomb
