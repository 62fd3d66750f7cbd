# Which links touch the ground during one control step (paper sec V.A-B), read off the
# posture held over the step (YawTargets.phi_hold, the step midpoint).
std_msgs/Header header   # stamp = simulation time of the step
uint64 step              # control step index k
string gait              # lateral_undulation | sidewinding | sinus_lifting
bool[] grounded          # n values, link 1 (head) first
