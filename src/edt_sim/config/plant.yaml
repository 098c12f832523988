# Parameters of the plant node (ros2 run edt_sim plant). ROS 2 parameter-file layout; the key
# "/**/plant" applies to the node named plant under any namespace (-r __ns:=/edt).
# These values fly the orbit_raising scenario (Tragesser & San 2003, Eqs. 18-21) at a 10 s
# control period. `edt transfer` and transfer.launch.py overlay a scenario's values on this file;
# the mapping scenario key -> parameter is in docs/parameters.md.
/**/plant:
  ros__parameters:
    initial_a_km: 6878.0             # [km] initial semimajor axis (scenario initial.a_km)
    initial_e: 0.02                  # [-] initial eccentricity (initial.e)
    initial_inclination_deg: 30.0    # [deg] to the magnetic equator (initial.i_deg)
    initial_raan_deg: 0.0            # [deg] ascending node (initial.raan_deg)
    initial_argp_deg: 30.0           # [deg] argument of periapsis (initial.argp_deg)
    initial_nu_deg: 0.0              # [deg] true anomaly (initial.nu_deg)
    mass_kg: 1000.0                  # [kg] total system mass (vehicle.mass_kg)
    tether_length_km: 15.0           # [km] tether length (vehicle.tether_length_km)
    current_limit_a: 5.0             # [A] larger |I| commands are clipped (vehicle.current_limit_A)
    control_period_s: 10.0           # [s] sim time advanced per current command (--control-period)
    rtol: 1.0e-10                    # [-] integrator relative tolerance
    atol: 1.0e-10                    # [km, km/s] integrator absolute tolerance
    command_timeout_s: 5.0           # [s] wall time without a command before holding 0 A
    clock_period_s: 600.0            # [s] sim time between /clock messages (0: every step)
    diagnostics_period_s: 1.0        # [s] sim time between /diagnostics statuses (at most one a step; and on a change)
    expected_subscribers: 2          # [-] elements subscribers before step 0 (guidance, controller; +1 per recorder)
    expected_truth_subscribers: 0    # [-] with nav_enabled: elements_truth readers (recorders) before step 0
    expected_libration_subscribers: 0   # [-] with libration_enabled: libration readers (controller, recorders) before step 0
    command_publisher: current_controller   # tether_current accepted only from this node (its writer GID)
    law_publisher: guidance          # current_law accepted only from this node (its writer GID)
    env_gravity: point               # environment.gravity: point | j2
    env_field: aligned_dipole        # environment.field: aligned_dipole (the paper) | tilted_dipole | igrf
    env_tilt_deg: 0.0                # [deg] environment.tilt_deg (tilted_dipole)
    env_longitude_deg: 0.0           # [deg] environment.longitude_deg (tilted_dipole)
    env_igrf_degree: 13              # [-] environment.igrf_degree (igrf)
    env_epoch_utc: "2003-01-01T00:00:00Z"   # environment.epoch_utc: t = 0
    env_plasma: inertial             # environment.plasma: inertial | corotating
    tether_resistance_ohm: -1.0      # [ohm] vehicle.tether_resistance_ohm; < 0: from the length
    power_limit_w: 0.0               # [W] vehicle.power_limit_W; 0: no power limit (the controller clips)
    env_ionosphere: none             # environment.ionosphere: none | iri (the plasma bounds the collected current)
    env_atmosphere: none             # environment.atmosphere: none | nrlmsis (drag)
    env_f107_sfu: 150.0              # [sfu] environment.space_weather.f107_sfu
    env_f107a_sfu: 150.0             # [sfu] environment.space_weather.f107a_sfu (81-day mean)
    env_ap: 15.0                     # [-] environment.space_weather.ap
    tether_width_mm: 0.0             # [mm] vehicle.tether.width_mm; 0: the default tape
    tether_thickness_mm: 0.05        # [mm] vehicle.tether.thickness_mm
    tether_conductivity_s_m: 35714285.71428572   # [S/m] vehicle.tether.conductivity_S_m (aluminium)
    emitter_drop_v: 30.0             # [V] vehicle.tether.emitter_drop_V
    drag_area_m2: 0.0                # [m^2] vehicle.drag_area_m2 (the tape's added)
    drag_coefficient: 2.2            # [-] vehicle.drag_coefficient
    nav_enabled: false               # navigation: the flight software sees measured elements (elements_truth: the truth)
    nav_position_sigma_m: 10.0       # [m] navigation.position_sigma_m, per axis
    nav_velocity_sigma_m_s: 0.05     # [m/s] navigation.velocity_sigma_m_s, per axis
    nav_period_s: 10.0               # [s] navigation.period_s between fixes
    nav_position_bias_m: 0.0         # [m] navigation.position_bias_m on every axis
    nav_dropout_probability: 0.0     # [-] navigation.dropout_probability of a lost fix
    nav_seed: 1                      # [-] navigation.seed of the sensor's draws
    nav_propagation: kepler          # navigation.propagation between fixes: kepler | hold
    libration_enabled: false         # environment.libration: the tether librates (dumbbell)
    tip_mass_kg: 0.0                 # [kg] vehicle.tip_mass_kg
    tether_mass_kg: 0.0              # [kg] vehicle.tether_mass_kg
    libration_pitch_rad: 0.0         # [rad] environment.libration.pitch_deg
    libration_roll_rad: 0.0          # [rad] environment.libration.roll_deg
    libration_pitch_rate_rad_s: 0.0  # [rad/s] environment.libration.pitch_rate_deg_s
    libration_roll_rate_rad_s: 0.0   # [rad/s] environment.libration.roll_rate_deg_s
    libration_angle_sigma_rad: 0.0017453292519943296   # [rad] navigation.libration_angle_sigma_deg
    libration_rate_sigma_rad_s: 1.7453292519943296e-06   # [rad/s] navigation.libration_rate_sigma_deg_s
    libration_period_s: 10.0         # [s] navigation.libration_period_s
