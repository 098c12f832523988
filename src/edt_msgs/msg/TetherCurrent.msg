# Tether current commanded for one control period (positive: away from the Earth, Eq. 2).
std_msgs/Header header          # stamp: simulation time of the period start it applies to [sim time]
uint64 step                     # [-] control step this command answers
float64 current_a               # [A] commanded current, within the limit
float64 unclipped_current_a     # [A] value of the law before clipping
bool saturated                  # [-] true if the limit clipped the law
bool law_active                 # [-] false: no valid law, 0 A commanded
uint32 segment_index            # [-] segment of the law that produced it
