# orbit_raising_realistic at solar minimum (F10.7 70, ap 5) with the truth's IRI ionosphere
# bounding the passive current of the bare tape (30 mm x 0.05 mm aluminium, 30 V emitter drop)
# and NRLMSIS 2.1 drag on the tape and a 2 m^2 body. docs/plasma.md.
name: orbit_raising_plasma_solar_min
vehicle: {mass_kg: 1000, tether_length_km: 15, current_limit_A: 5, tether_resistance_ohm: 280,
          tether: {width_mm: 30, thickness_mm: 0.05, emitter_drop_V: 30},
          drag_area_m2: 2, drag_coefficient: 2.2}
initial: {a_km: 6878, e: 0.02, i_deg: 30, raan_deg: 0, argp_deg: 30, nu_deg: 0}
change: {a_km: 200, e: 0, i_deg: 0, raan_deg: 0, argp_deg: 0}
environment: {gravity: j2, field: igrf, igrf_degree: 13, epoch_utc: "2003-01-01T00:00:00Z",
              plasma: corotating, ionosphere: iri, atmosphere: nrlmsis,
              space_weather: {f107_sfu: 70, f107a_sfu: 70, ap: 5}}
guidance: {segments: 5, mode: precise, free: [argp, raan]}
