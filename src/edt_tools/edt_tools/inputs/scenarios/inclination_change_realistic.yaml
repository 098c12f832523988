# The paper's inclination change (Eqs. 22-25) on the realistic plant: J2 gravity, IGRF-14 (degree 13)
# at the epoch, co-rotating plasma, 280 ohm, no power limit. omega and Omega are left free; a, e and
# i are targeted as mean elements. Elements are equatorial (geographic).
name: inclination_change_realistic
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5, tether_resistance_ohm: 280}
initial: {a_km: 6878, e: 0.02, i_deg: 30, raan_deg: 0, argp_deg: 30, nu_deg: 0}
change: {a_km: 0, e: 0, i_deg: -5, raan_deg: 0, argp_deg: 0}
environment: {gravity: j2, field: igrf, igrf_degree: 13, epoch_utc: "2003-01-01T00:00:00Z",
              plasma: corotating}
guidance: {segments: 5, mode: precise, free: [argp, raan]}
