# landsat_realistic with the plasma and the atmosphere: the truth's ionosphere (IRI at F10.7 150,
# the epoch's day repeating) bounds the current the passive bare tape (30 mm x 0.05 mm aluminium,
# 30 V emitter drop) collects where it flows with the EMF, and NRLMSIS 2.1 drags the tape and a
# 2 m^2 body (C_D 2.2). docs/plasma.md.
name: landsat_plasma
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5, tether_resistance_ohm: 280,
          tether: {width_mm: 30, thickness_mm: 0.05, emitter_drop_V: 30},
          drag_area_m2: 2, drag_coefficient: 2.2}
initial: {a_km: 6961, e: 0.001, i_deg: 98.2, raan_deg: 90.4, argp_deg: 4.7, nu_deg: 0}
change: {a_km: 120, e: -0.0001, i_deg: -0.06, raan_deg: -8.9, argp_deg: 29.3}
environment: {gravity: j2, field: igrf, igrf_degree: 13, epoch_utc: "2003-01-01T00:00:00Z",
              plasma: corotating, ionosphere: iri, atmosphere: nrlmsis,
              space_weather: {f107_sfu: 150, f107a_sfu: 150, ap: 15}}
guidance: {segments: 5, mode: precise}
