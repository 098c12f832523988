# The paper's Landsat-4 to Landsat-5 case (Eqs. 26-29) on the realistic plant: a rendezvous with the
# J2-drifting Landsat-5 orbit (target = initial + change at the epoch, as mean elements, drifting with
# its own J2 secular rates), J2 gravity, IGRF-14 (degree 13) at the epoch, co-rotating plasma,
# 280 ohm (15 km of 1.5 mm^2 aluminium) and a 5 kW peak supply-power limit. Elements are
# equatorial (geographic).
name: landsat_realistic_5kw
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5, tether_resistance_ohm: 280,
          power_limit_W: 5000}
initial: {a_km: 6961, e: 0.001, i_deg: 98.2, raan_deg: 90.4, argp_deg: 4.7, nu_deg: 0}
change: {a_km: 120, e: -0.0001, i_deg: -0.06, raan_deg: -8.9, argp_deg: 29.3}
environment: {gravity: j2, field: igrf, igrf_degree: 13, epoch_utc: "2003-01-01T00:00:00Z",
              plasma: corotating}
guidance: {segments: 5, mode: precise}
