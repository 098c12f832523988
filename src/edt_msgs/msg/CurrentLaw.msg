# Current-law coefficients of Eq. 11, I = X1 + X2 cos(nu) + X3 sin(nu) + X4 cos 2u + X5 sin 2u
# (u = nu + omega), valid from segment_start until segment_start + segment_duration_s; or the
# costate law (law_kind costate, below).
std_msgs/Header header          # stamp: simulation time the law was planned at [sim time]
bool active                     # [-] false: a zero law (no transfer, cancelled or completed)
float64[5] x_a                  # [A] X1..X5
uint32 segment_index            # [-] 0-based index of this segment
uint32 segment_count            # [-] number of guidance segments N
builtin_interfaces/Time segment_start  # simulation time the segment starts [sim time]
float64 segment_duration_s      # [s] planned duration of this segment
float64 tof_s                   # [s] time of flight of this solution (Eq. 16)
float64 current_limit_a         # [A] current limit the law was scaled to
float64 target_a_km             # [km] target semimajor axis
float64 target_e                # [-] target eccentricity
float64 target_inclination_rad  # [rad] target inclination
float64 target_raan_rad         # [rad] target node
float64 target_argp_rad         # [rad] target argument of periapsis
float64 overdrive               # [-] K of the flown current clip(K law, -limit, limit); inf: sign law; 0 means 1
string guidance_mode            # [-] paper | precise
# Environment-aware guidance (realistic plant): nu measured from the predicted mean perigee,
# omega_m(t) = argp_ref_rad + argp_rate_rad_s * (t - segment_start), nu = u - omega_m (u osculating);
# for Eq. 11 and for the costate law's rows (law_kind costate).
bool mean_perigee               # [-] true: use omega_m(t) above instead of the osculating perigee
float64 argp_ref_rad            # [rad] omega_m at segment_start
float64 argp_rate_rad_s         # [rad/s] rate of omega_m
# Version 2: the costate law (edt_core/guidance/law/costate_law.py): I = clip(K s) or, K = inf, the end of
# the band of both limits with the sign of s; s = costates . b(r, v, B) on the onboard field, b the
# instantaneous rates per ampere of the rows (a [km], e, omega, i, Omega [rad]) or, costate_nodal,
# (a, e cos omega, e sin omega, i, Omega); K is the overdrive above (K s in A). These fields were
# appended at the END so that bags recorded with version 1 stay readable; a version-1 law is Eq. 11.
string law_kind                 # [-] eq11 (also ''; the x_a above) | costate (the fields below)
float64[] costates              # [A^2 s per element unit] lambda on the 5 rows of b (0: row not steered)
bool costate_nodal              # [-] true: costates on the nodal rows (e cos omega, e sin omega)
