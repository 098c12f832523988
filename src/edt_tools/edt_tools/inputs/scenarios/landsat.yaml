# Tragesser & San (2003), "General Orbit Change": Landsat-4 to Landsat-5, Eqs. 26-29.
name: landsat
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5}
initial: {a_km: 6961, e: 0.001, i_deg: 98.2, raan_deg: 90.4, argp_deg: 4.7, nu_deg: 0}
change: {a_km: 120, e: -0.0001, i_deg: -0.06, raan_deg: -8.9, argp_deg: 29.3}
guidance: {segments: 5}
