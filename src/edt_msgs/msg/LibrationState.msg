# The tether's libration as the flight software sees it: the plant's attitude sensor's measurement
# (without a navigation sensor the truth's attitude) of the step it belongs to, published before
# that step's elements. Pitch in the orbit plane, roll out of it (docs/libration.md).
std_msgs/Header header          # stamp: simulation time of the step [sim time]
uint64 step                     # [-] control-step index of the elements this attitude belongs to
float64 pitch_rad               # [rad] pitch alpha, in the orbit plane from the local vertical
float64 roll_rad                # [rad] roll beta, out of the orbit plane
float64 pitch_rate_rad_s        # [rad/s] d alpha / dt
float64 roll_rate_rad_s         # [rad/s] d beta / dt
