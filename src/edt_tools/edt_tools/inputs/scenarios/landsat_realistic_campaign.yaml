# The Monte Carlo campaign of landsat_realistic: the truth is landsat_realistic (IGRF-14
# degree 13); the flight software models the field to degree 3 and sees
# GPS-grade navigation (10 m, 0.05 m/s every 10 s); per run the initial elements, the tether's
# length and resistance (+-5 %, the onboard model keeps the nominal values) and the start phase
# (uniform) are dispersed. The main segments fly the costate law at K = inf (the bang-bang of the
# time-optimal bound, re-solved on the onboard model at each of 40 segments): its current sits on
# the band's ends whatever the model's authority, where Eq. 11's shape follows the model's matrix
# (Eq. 11, 40 segments: TOF p99 1.052x / 1.099x that of the same runs without errors;
# docs/results_campaign.md).
name: landsat_realistic_campaign
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5, tether_resistance_ohm: 280}
initial: {a_km: 6961, e: 0.001, i_deg: 98.2, raan_deg: 90.4, argp_deg: 4.7, nu_deg: 0}
change: {a_km: 120, e: -0.0001, i_deg: -0.06, raan_deg: -8.9, argp_deg: 29.3}
environment: {gravity: j2, field: igrf, igrf_degree: 13, epoch_utc: "2003-01-01T00:00:00Z",
              plasma: corotating}
guidance: {segments: 40, mode: precise, law: costate, overdrive: inf}
onboard: {field: igrf, igrf_degree: 3}
navigation: {position_sigma_m: 10, velocity_sigma_m_s: 0.05, period_s: 10,
             position_bias_m: 0, dropout_probability: 0, seed: 1}
dispersions: {initial: {a_km: 0.5, e: 1.0e-4, i_deg: 0.01, raan_deg: 0.01, argp_deg: 0.5},
              nu_deg: uniform, tether_length_pct: 5, tether_resistance_pct: 5, mass_pct: 0,
              runs: 200, seed: 1,
              goals: {argp_deg: 0.05}}
