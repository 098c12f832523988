# landsat_realistic with a librating tether: the truth integrates the pitch and roll of a rigid
# dumbbell (docs/libration.md) with the orbit; the force and the EMF act along the tether. The
# 15 km tether (61 kg of aluminium) hangs from the 889 kg body with a 50 kg tip mass (m* 64 kg); the
# plant measures the libration with the navigation sensor's attitude keys and the controller shapes
# the commanded current to keep it inside |pitch| <= 20 deg, |roll| <= 15 deg.
name: landsat_libration
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5, tether_resistance_ohm: 280,
          tip_mass_kg: 50, tether_mass_kg: 61}
initial: {a_km: 6961, e: 0.001, i_deg: 98.2, raan_deg: 90.4, argp_deg: 4.7, nu_deg: 0}
change: {a_km: 120, e: -0.0001, i_deg: -0.06, raan_deg: -8.9, argp_deg: 29.3}
environment: {gravity: j2, field: igrf, igrf_degree: 13, epoch_utc: "2003-01-01T00:00:00Z",
              plasma: corotating,
              libration: {model: dumbbell, pitch_deg: 2, roll_deg: 1, pitch_rate_deg_s: 0,
                          roll_rate_deg_s: 0}}
guidance: {segments: 5, mode: precise}
libration: {pitch_limit_deg: 20, roll_limit_deg: 15}
