# Parameters of the guidance node (ros2 run edt_guidance guidance), the Transfer action server.
# The key "/**/guidance" applies under any namespace. Values of the orbit_raising scenario; the
# target, segments and current limit come with each Transfer goal, not from here (a goal whose
# limit exceeds current_limit_a, the vehicle's, is refused).
/**/guidance:
  ros__parameters:
    use_sim_time: true               # sim time from the plant's /clock
    mass_kg: 1000.0                  # [kg] system mass the guidance assumes (vehicle.mass_kg)
    tether_length_km: 15.0           # [km] tether length the guidance assumes (vehicle.tether_length_km)
    matrix: corrected                # averaged matrix A: corrected, paper or exact (guidance.matrix)
    grid_step_deg: 1.0               # [deg] step of the I_max enumeration grid (guidance.grid_step_deg)
    feedback_period_steps: 500       # [-] control steps between Transfer feedback messages
    diagnostics_period_s: 1.0        # [s] sim time between /diagnostics statuses (at most one a step; and on a change)
    poll_period_s: 0.02              # [s] wall time between takes of the elements and commands
    free_elements: ""                # realistic plant, precise goals: argp, raan left free (guidance.free)
    navigation: false                # the elements are measured (scenario navigation:): estimate, terminal phase
    current_limit_a: 5.0             # [A] the vehicle's limit: a goal above it is refused (vehicle.current_limit_A)
    elements_publisher: plant        # elements accepted only from this node (its writer GID)
    command_publisher: current_controller   # tether_current (the result's max |I|) only from this node
    env_gravity: point               # environment.gravity: point | j2
    env_field: aligned_dipole        # environment.field: aligned_dipole (the paper) | tilted_dipole | igrf
    env_tilt_deg: 0.0                # [deg] environment.tilt_deg (tilted_dipole)
    env_longitude_deg: 0.0           # [deg] environment.longitude_deg (tilted_dipole)
    env_igrf_degree: 13              # [-] environment.igrf_degree (igrf)
    env_epoch_utc: "2003-01-01T00:00:00Z"   # environment.epoch_utc: t = 0
    env_plasma: inertial             # environment.plasma: inertial | corotating
    tether_resistance_ohm: -1.0      # [ohm] vehicle.tether_resistance_ohm; < 0: from the length
    power_limit_w: 0.0               # [W] vehicle.power_limit_W; 0: no power limit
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
