"""The scenarios several tests fly: a raise from the paper's initial orbit on the realistic plant, and
a power-limited costate raise from a 700 km near-circular orbit."""


def realistic_raise(delta_a_km: float, name: str, onboard: dict | None = None, **blocks: object) -> dict:
    """A scenario file's content: a raise of ``delta_a_km`` from the paper's initial orbit (6878 km,
    e 0.02, i 30 deg) on the realistic plant (J2, IGRF degree 13, corotating plasma, 2003-01-01),
    flown in precise mode with the node and perigee free by flight software on IGRF degree 3.
    ``onboard`` adds to the onboard block; ``blocks`` add or replace top-level blocks."""
    return {
        "name": name,
        "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5,
                    "tether_resistance_ohm": 280},
        "initial": {"a_km": 6878.0, "e": 0.02, "i_deg": 30, "raan_deg": 0, "argp_deg": 30, "nu_deg": 0},
        "change": {"a_km": delta_a_km},
        "environment": {"gravity": "j2", "field": "igrf", "igrf_degree": 13,
                        "epoch_utc": "2003-01-01T00:00:00Z", "plasma": "corotating"},
        "guidance": {"segments": 1, "mode": "precise", "free": ["argp", "raan"]},
        "onboard": {"field": "igrf", "igrf_degree": 3, **(onboard or {})},
        **blocks,
    }


def costate_power_limited_raise(delta_a_km: float, i_deg: float, segments: int) -> dict:
    """A scenario file's content (no name): a raise of ``delta_a_km`` from a 7078 km, e 0.001 orbit
    at ``i_deg`` under a 2 kW supply (280 ohm, 5 A), e and i unchanged, on the realistic plant
    (J2, IGRF degree 13, corotating plasma, 2003-01-01), its ``segments`` main segments on the
    costate law at K = inf with the node and perigee free; the flight software's model exact."""
    return {
        "vehicle": {"mass_kg": 1000, "tether_length_km": 15, "current_limit_A": 5,
                    "tether_resistance_ohm": 280, "power_limit_W": 2000},
        "initial": {"a_km": 7078, "e": 0.001, "i_deg": i_deg, "raan_deg": 10, "argp_deg": 90, "nu_deg": 0},
        "change": {"a_km": delta_a_km, "e": 0, "i_deg": 0},
        "environment": {"gravity": "j2", "field": "igrf", "igrf_degree": 13,
                        "epoch_utc": "2003-01-01T00:00:00Z", "plasma": "corotating"},
        "guidance": {"segments": segments, "mode": "precise", "law": "costate", "overdrive": "inf",
                     "free": ["argp", "raan"]},
    }
