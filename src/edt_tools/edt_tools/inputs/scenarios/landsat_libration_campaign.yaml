# The Monte Carlo campaign of landsat_libration: landsat_realistic_campaign's onboard and navigation
# errors (the onboard field to degree 3, GPS-grade navigation, the libration sensor at 0.1 deg and
# 1e-4 deg/s every 10 s) with the librating tether kept inside |pitch| <= 20 deg, |roll| <= 15 deg.
# Per run, beside landsat_realistic_campaign's draws, the initial libration (1 deg, 1e-3 deg/s) and
# the tip and tether masses (+-10 %, +-5 %) are dispersed. A run succeeds within the goals and the
# envelope; its TOF is compared with the same dispersed truth flown with the rigid tether.
name: landsat_libration_campaign
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5, tether_resistance_ohm: 280,
          tip_mass_kg: 50, tether_mass_kg: 61}
initial: {a_km: 6961, e: 0.001, i_deg: 98.2, raan_deg: 90.4, argp_deg: 4.7, nu_deg: 0}
change: {a_km: 120, e: -0.0001, i_deg: -0.06, raan_deg: -8.9, argp_deg: 29.3}
environment: {gravity: j2, field: igrf, igrf_degree: 13, epoch_utc: "2003-01-01T00:00:00Z",
              plasma: corotating,
              libration: {model: dumbbell, pitch_deg: 2, roll_deg: 1, pitch_rate_deg_s: 0,
                          roll_rate_deg_s: 0}}
guidance: {segments: 40, mode: precise, law: costate, overdrive: inf}
libration: {pitch_limit_deg: 20, roll_limit_deg: 15}
onboard: {field: igrf, igrf_degree: 3}
navigation: {position_sigma_m: 10, velocity_sigma_m_s: 0.05, period_s: 10,
             position_bias_m: 0, dropout_probability: 0, seed: 1,
             libration_angle_sigma_deg: 0.1, libration_rate_sigma_deg_s: 1.0e-4, libration_period_s: 10}
dispersions: {initial: {a_km: 0.5, e: 1.0e-4, i_deg: 0.01, raan_deg: 0.01, argp_deg: 0.5},
              nu_deg: uniform, tether_length_pct: 5, tether_resistance_pct: 5, mass_pct: 0,
              libration: {pitch_deg: 1, roll_deg: 1, pitch_rate_deg_s: 1.0e-3, roll_rate_deg_s: 1.0e-3},
              tip_mass_pct: 10, tether_mass_pct: 5,
              runs: 200, seed: 1,
              goals: {argp_deg: 0.05}}
