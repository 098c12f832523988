# Parameters of the guidance node (ros2 run edt_guidance guidance), the Transfer action server.
# The key "/**/guidance" applies under any namespace. Values of the orbit_raising scenario; the
# target, segments and current limit come with each Transfer goal, not from here.
/**/guidance:
  ros__parameters:
    use_sim_time: true               # sim time from the plant's /clock
    mass_kg: 1000.0                  # [kg] system mass the guidance assumes (vehicle.mass_kg)
    tether_length_km: 15.0           # [km] tether length the guidance assumes (vehicle.tether_length_km)
    matrix: corrected                # averaged matrix A: corrected, paper or exact (guidance.matrix)
    grid_step_deg: 1.0               # [deg] step of the I_max enumeration grid (guidance.grid_step_deg)
    feedback_period_steps: 500       # [-] control steps between Transfer feedback messages
