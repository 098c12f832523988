# inclination_change_realistic with a 2 kW peak supply-power limit: the controller clips every
# command into both limits; the environment-aware guidance scales its TOF so that the enumeration
# grid stays within both (Eq. 16 generalised). omega and Omega free; a, e, i targeted as mean
# elements. Elements are equatorial (geographic).
name: inclination_change_realistic_2kw
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5, tether_resistance_ohm: 280,
          power_limit_W: 2000}
initial: {a_km: 6878, e: 0.02, i_deg: 30, raan_deg: 0, argp_deg: 30, nu_deg: 0}
change: {a_km: 0, e: 0, i_deg: -5, raan_deg: 0, argp_deg: 0}
environment: {gravity: j2, field: igrf, igrf_degree: 13, epoch_utc: "2003-01-01T00:00:00Z",
              plasma: corotating}
guidance: {segments: 5, mode: precise, free: [argp, raan]}
