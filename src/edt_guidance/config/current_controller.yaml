# Parameters of the current-controller node (ros2 run edt_guidance current_controller).
# The key "/**/current_controller" applies under any namespace. The current limit flown comes
# with each CurrentLaw message (the goal's limit); a law whose limit exceeds current_limit_a is refused.
/**/current_controller:
  ros__parameters:
    use_sim_time: true               # sim time from the plant's /clock
    law_timeout_s: 30.0              # [s] wall time to wait for the next segment's law before 0 A
    diagnostics_period_s: 1.0        # [s] sim time between /diagnostics statuses (at most one a step; and on a change)
    expected_subscribers: 2          # [-] command readers before the first answer (plant, guidance; +1 per recorder)
    current_limit_a: 5.0             # [A] the vehicle's limit: a law above it is refused (vehicle.current_limit_A)
    law_publisher: guidance          # current_law accepted only from this node (its writer GID)
    elements_publisher: plant        # elements accepted only from this node (its writer GID)
    tether_length_km: 15.0           # [km] for the motional EMF (vehicle.tether_length_km)
    mass_kg: 1000.0                  # [kg] system mass, for the costate law's rates (vehicle.mass_kg)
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
    envelope_pitch_limit_rad: 0.0    # [rad] libration.pitch_limit_deg; 0: no shaping
    envelope_roll_limit_rad: 0.0     # [rad] libration.roll_limit_deg
    libration_moment_sign: 1.0       # [-] sign of the current's first moment (from vehicle's masses)
