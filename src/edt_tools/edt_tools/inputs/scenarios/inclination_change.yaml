# Tragesser & San (2003), "Inclination Change": Eqs. 22-25, Fig. 6.
name: inclination_change
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5}
initial: {a_km: 6878, e: 0.02, i_deg: 30, raan_deg: 0, argp_deg: 30, nu_deg: 0}
change: {a_km: 0, e: 0, i_deg: -5, raan_deg: 0, argp_deg: 0}
guidance: {segments: 5}
