# The Monte Carlo campaign of landsat_plasma: the errors of landsat_realistic_campaign (IGRF-14
# degree 3 onboard, GPS-grade navigation, +-5 % tether length and resistance, uniform start phase)
# plus the plasma's: the truth's F10.7 (and its 81-day mean) within +-30 % and ap within +-50 %,
# the tape's conductivity within +-5 % and the emitter's drop within +-20 %; the onboard model
# keeps IRI and NRLMSIS at the nominal space weather and the nominal tape (docs/plasma.md).
name: landsat_plasma_campaign
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5, tether_resistance_ohm: 280,
          tether: {width_mm: 30, thickness_mm: 0.05, emitter_drop_V: 30},
          drag_area_m2: 2, drag_coefficient: 2.2}
initial: {a_km: 6961, e: 0.001, i_deg: 98.2, raan_deg: 90.4, argp_deg: 4.7, nu_deg: 0}
change: {a_km: 120, e: -0.0001, i_deg: -0.06, raan_deg: -8.9, argp_deg: 29.3}
environment: {gravity: j2, field: igrf, igrf_degree: 13, epoch_utc: "2003-01-01T00:00:00Z",
              plasma: corotating, ionosphere: iri, atmosphere: nrlmsis,
              space_weather: {f107_sfu: 150, f107a_sfu: 150, ap: 15}}
guidance: {segments: 40, mode: precise, law: costate, overdrive: inf}
onboard: {field: igrf, igrf_degree: 3}
navigation: {position_sigma_m: 10, velocity_sigma_m_s: 0.05, period_s: 10,
             position_bias_m: 0, dropout_probability: 0, seed: 1}
dispersions: {initial: {a_km: 0.5, e: 1.0e-4, i_deg: 0.01, raan_deg: 0.01, argp_deg: 0.5},
              nu_deg: uniform, tether_length_pct: 5, tether_resistance_pct: 5, mass_pct: 0,
              f107_pct: 30, ap_pct: 50, conductivity_pct: 5, emitter_drop_pct: 20,
              runs: 200, seed: 1,
              goals: {argp_deg: 0.05}}
