# Osculating classical elements of the vehicle in the geomagnetic frame (the paper's elements:
# inclination and node measured from the magnetic equator), and the Cartesian state they come from.
std_msgs/Header header          # stamp: simulation time of the state [sim time]
uint64 step                     # [-] control-step index since the plant started
float64 control_period_s        # [s] period the plant advances per current command
float64 a_km                    # [km] semimajor axis
float64 e                       # [-] eccentricity
float64 inclination_rad         # [rad] inclination to the magnetic equator, [0, pi]
float64 raan_rad                # [rad] longitude of the ascending node, [0, 2 pi)
float64 argp_rad                # [rad] argument of periapsis, [0, 2 pi)
float64 true_anomaly_rad        # [rad] true anomaly, [0, 2 pi)
float64[3] position_km          # [km] inertial position
float64[3] velocity_km_s        # [km/s] inertial velocity
float64 current_a               # [A] current the supply delivered at the start of the period that ended here (the command within the truth's current and power limits)
# Navigation (appended, so that bags recorded before stay readable): on ``elements`` with a
# navigation sensor the state and elements above are the measured ones, and the truth is on
# ``elements_truth``; without one, ``elements`` is the truth.
bool fix                        # [-] true: a new navigation fix was taken at this step
# The vehicle's supply (appended): what its power system measured over the same period.
float64 supply_power_w          # [W] supply power at that period's start, I (I R - V_emf) on the truth; > 0 delivered
# The plasma (appended): what bounded the current delivered over the same period.
float64 electron_density_m3     # [m^-3] the truth's electron density at that period's start (0 without an ionosphere)
