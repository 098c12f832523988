"""The IRI and NRLMSIS grids against direct PyIRI and pymsis calls at random points.

Stated error (docs/plasma.md): the interpolated electron density within 20 % of IRI's, the mass
density within 5 % of NRLMSIS's, between 350 and 1200 km and latitudes within 80 deg.
"""

import datetime as dt

import numpy as np
import pytest
from edt_core.physics import plasma_grid as pg

DAY = dt.date(2003, 1, 1)
WEATHER = pg.SpaceWeather(f107_sfu=150.0, f107a_sfu=140.0, ap=15.0)


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("EDT_CACHE_DIR", str(tmp_path))


def test_ionosphere_grid_matches_direct_iri_calls():
    grid = pg.ionosphere_grid(DAY, WEATHER.f107_sfu).ravel()
    rng = np.random.default_rng(11)
    errors = []
    for _ in range(3):
        ut = rng.uniform(0.0, 23.0)
        lon, lat = rng.uniform(0.0, 360.0, 8), rng.uniform(-80.0, 80.0, 8)
        alt = np.sort(rng.uniform(350.0, 1200.0, 3))
        direct = pg.iri_electron_density_m3(DAY, [ut], lon, lat, alt, WEATHER.f107_sfu)[0]
        for j in range(alt.size):
            for p in range(lon.size):
                errors.append(pg.grid_density(grid, 0, ut, alt[j], lat[p], lon[p]) / direct[j, p] - 1.0)
    assert np.max(np.abs(errors)) < 0.20


def test_atmosphere_grid_matches_direct_msis_calls():
    grid = pg.atmosphere_grid(DAY, WEATHER).ravel()
    rng = np.random.default_rng(12)
    n = 100
    ut, lon = rng.uniform(0.0, 23.0, n), rng.uniform(0.0, 360.0, n)
    lat, alt = rng.uniform(-80.0, 80.0, n), rng.uniform(350.0, 1200.0, n)
    times = np.datetime64(DAY.isoformat()) + (ut * 3600.0).astype("timedelta64[s]")
    direct = pg.msis_mass_density_kg_m3(times, lon, lat, alt, WEATHER)
    got = np.array([pg.grid_density(grid, 0, ut[k], alt[k], lat[k], lon[k]) for k in range(n)])
    assert np.max(np.abs(got / direct - 1.0)) < 0.05


def test_grid_is_cached_on_disk_by_its_inputs(tmp_path):
    first = pg.atmosphere_grid(DAY, WEATHER)
    assert len(list(tmp_path.glob("msis_*.npy"))) == 1
    assert np.array_equal(pg.atmosphere_grid(DAY, WEATHER), first)
    pg.atmosphere_grid(DAY, pg.SpaceWeather(f107_sfu=200.0, f107a_sfu=140.0, ap=15.0))
    assert len(list(tmp_path.glob("msis_*.npy"))) == 2


def test_geodetic_altitude_of_the_pole_and_the_equator():
    lat, lon, h = pg.geodetic(0.0, 0.0, 6356.752 + 700.0)
    assert lat == pytest.approx(90.0) and h == pytest.approx(700.0, abs=1e-3)
    lat, lon, h = pg.geodetic(0.0, -(6378.137 + 500.0), 0.0)
    assert lat == pytest.approx(0.0, abs=1e-12) and lon == pytest.approx(270.0) and h == pytest.approx(500.0)


@pytest.mark.parametrize("field", ["f107_sfu", "f107a_sfu", "ap"])
def test_space_weather_out_of_range_names_the_field(field):
    with pytest.raises(ValueError, match=field):
        pg.SpaceWeather(**{field: -5.0})
