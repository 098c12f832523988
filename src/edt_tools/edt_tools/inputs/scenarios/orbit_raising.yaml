# Tragesser & San (2003), "Orbit Raising": Eqs. 18-21, Figs. 3-5.
name: orbit_raising
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5}
initial: {a_km: 6878, e: 0.02, i_deg: 30, raan_deg: 0, argp_deg: 30, nu_deg: 0}
change: {a_km: 200, e: 0, i_deg: 0, raan_deg: 0, argp_deg: 0}
guidance: {segments: 5}
