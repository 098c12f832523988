"""The ionosphere (IRI) and the thermosphere (NRLMSIS) on a grid, built once, read in the compiled RHS.

A grid holds ln of a density on the axes (UT hour of the epoch's day, geodetic altitude, geodetic
latitude, longitude), evaluated by PyIRI (electron density [m^-3], F10.7 given) or pymsis (total
mass density [kg/m^3], F10.7, its 81-day mean and ap given, so that nothing is downloaded). The
day's diurnal cycle repeats for the whole flight (UT and longitude are periodic; altitude and
latitude are clamped to the grid). :func:`grid_density` interpolates ln density quadrilinearly;
docs/plasma.md states its error against direct calls. Grids are cached on disk keyed by their
inputs (``EDT_CACHE_DIR``, default ~/.cache/edt).
"""

import datetime as _dt
import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

DUT_H, ALT0_KM, DALT_KM, NALT, DLAT_DEG, DLON_DEG = 1.0, 200.0, 50.0, 29, 5.0, 15.0
UT_AXIS_H: np.ndarray = np.arange(0.0, 24.0, DUT_H)
ALT_AXIS_KM: np.ndarray = ALT0_KM + DALT_KM * np.arange(NALT)
LAT_AXIS_DEG: np.ndarray = np.arange(-90.0, 90.0 + DLAT_DEG / 2, DLAT_DEG)
LON_AXIS_DEG: np.ndarray = np.arange(0.0, 360.0, DLON_DEG)
GRID_SHAPE: tuple[int, int, int, int] = (UT_AXIS_H.size, ALT_AXIS_KM.size, LAT_AXIS_DEG.size,
                                         LON_AXIS_DEG.size)
GRID_SIZE: int = int(np.prod(GRID_SHAPE))
_CACHE_VERSION = "1"

WGS84_A_KM: float = 6378.137
WGS84_E2: float = 6.69437999014e-3


@dataclass(frozen=True)
class SpaceWeather:
    """Solar and geomagnetic activity: F10.7 of the day [sfu], its 81-day mean [sfu], daily Ap [-]."""

    f107_sfu: float = 150.0
    f107a_sfu: float = 150.0
    ap: float = 15.0

    def __post_init__(self) -> None:
        for name in ("f107_sfu", "f107a_sfu"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and 50.0 <= value <= 400.0):
                raise ValueError(f"space_weather.{name}: must be a number in [50, 400] sfu, got {value!r}")
        if not (isinstance(self.ap, int | float) and math.isfinite(self.ap) and 0.0 <= self.ap <= 400.0):
            raise ValueError(f"space_weather.ap: must be a number in [0, 400], got {self.ap!r}")


def _cache_path(kind: str, key: str) -> Path:
    root = Path(os.environ.get("EDT_CACHE_DIR", Path.home() / ".cache" / "edt"))
    digest = hashlib.sha256(f"{_CACHE_VERSION}|{kind}|{key}".encode()).hexdigest()[:24]
    return root / f"{kind}_{digest}.npy"


def _cached(kind: str, key: str, build) -> np.ndarray:
    path = _cache_path(kind, key)
    try:
        grid = np.load(path)
        if grid.shape == GRID_SHAPE:
            return grid
    except (OSError, ValueError):
        pass
    grid = build()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp.npy")
        np.save(tmp, grid)
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only cache only costs the rebuild
    return grid


def iri_electron_density_m3(day: _dt.date, ut_h: np.ndarray, lon_deg: np.ndarray, lat_deg: np.ndarray,
                            alt_km: np.ndarray, f107_sfu: float) -> np.ndarray:
    """PyIRI's electron density [m^-3], shape (ut, alt, point) for the points (lon, lat)."""
    import PyIRI
    import PyIRI.main_library as iri
    *_, edp = iri.IRI_density_1day(day.year, day.month, day.day, np.asarray(ut_h, float),
                                   np.asarray(lon_deg, float), np.asarray(lat_deg, float),
                                   np.asarray(alt_km, float), float(f107_sfu), PyIRI.coeff_dir, 0)
    return edp


def msis_mass_density_kg_m3(times: np.ndarray, lon_deg: np.ndarray, lat_deg: np.ndarray,
                            alt_km: np.ndarray, weather: SpaceWeather) -> np.ndarray:
    """NRLMSIS 2.1 total mass density [kg/m^3] on the grid (times, lon, lat, alt)."""
    import pymsis
    n = len(times)
    out = pymsis.calculate(times, lon_deg, lat_deg, alt_km, f107s=np.full(n, weather.f107_sfu),
                           f107as=np.full(n, weather.f107a_sfu), aps=np.full((n, 7), weather.ap))
    return out[..., 0]


def ionosphere_grid(day: _dt.date, f107_sfu: float) -> np.ndarray:
    """ln N_e [ln m^-3] on (UT, alt, lat, lon) from PyIRI for ``day`` at ``f107_sfu``."""
    def build() -> np.ndarray:
        lon, lat = np.meshgrid(LON_AXIS_DEG, LAT_AXIS_DEG)
        edp = iri_electron_density_m3(day, UT_AXIS_H, lon.ravel(), lat.ravel(), ALT_AXIS_KM, f107_sfu)
        return np.log(np.maximum(edp, 1.0)).reshape(GRID_SHAPE)
    return _cached("iri", f"{day.isoformat()}|{f107_sfu!r}", build)


def atmosphere_grid(day: _dt.date, weather: SpaceWeather) -> np.ndarray:
    """ln rho [ln kg/m^3] on (UT, alt, lat, lon) from NRLMSIS 2.1 for ``day`` and ``weather``."""
    def build() -> np.ndarray:
        start = np.datetime64(day.isoformat())
        times = start + (UT_AXIS_H * 3600.0).astype("timedelta64[s]")
        rho = msis_mass_density_kg_m3(times, LON_AXIS_DEG, LAT_AXIS_DEG, ALT_AXIS_KM, weather)
        return np.log(rho).transpose(0, 3, 2, 1).copy()  # (t, lon, lat, alt) -> (t, alt, lat, lon)
    key = f"{day.isoformat()}|{weather.f107_sfu!r}|{weather.f107a_sfu!r}|{weather.ap!r}"
    return _cached("msis", key, build)


@njit(cache=True)
def geodetic(xe: float, ye: float, ze: float) -> tuple:
    """(geodetic latitude [deg], east longitude [deg] in [0, 360), altitude [km]) of an Earth-fixed
    position [km] on WGS84 (two fixed-point iterations: metres at LEO)."""
    p = math.sqrt(xe * xe + ye * ye)
    lon = math.degrees(math.atan2(ye, xe)) % 360.0
    lat = math.atan2(ze, p * (1.0 - WGS84_E2))
    h = 0.0
    for _ in range(2):
        s = math.sin(lat)
        n = WGS84_A_KM / math.sqrt(1.0 - WGS84_E2 * s * s)
        c = math.cos(lat)
        h = p / c - n if abs(c) > 1e-3 else abs(ze) / abs(s) - n * (1.0 - WGS84_E2)
        lat = math.atan2(ze, p * (1.0 - WGS84_E2 * n / (n + h)))
    return math.degrees(lat), lon, h


@njit(cache=True)
def _axis(x: float, x0: float, dx: float, n: int, periodic: bool) -> tuple:
    s = (x - x0) / dx
    if periodic:
        s = s % n
        k = int(s)
        if k >= n:
            k = n - 1
        return k, (k + 1) % n, s - k
    if s <= 0.0:
        return 0, 1, 0.0
    if s >= n - 1:
        return n - 2, n - 1, 1.0
    k = int(s)
    return k, k + 1, s - k


@njit(cache=True)
def grid_density(grid: np.ndarray, offset: int, ut_h: float, alt_km: float, lat_deg: float,
                 lon_deg: float) -> float:
    """exp of the quadrilinear interpolation of a ln-density grid stored flat (C order,
    ``GRID_SHAPE``) in ``grid[offset:]`` at (UT [h], altitude [km], latitude [deg], longitude [deg])."""
    nt, na, nb, nl = GRID_SHAPE
    t0, t1, ft = _axis(ut_h, 0.0, DUT_H, nt, True)
    a0, a1, fa = _axis(alt_km, ALT0_KM, DALT_KM, na, False)
    b0, b1, fb = _axis(lat_deg, -90.0, DLAT_DEG, nb, False)
    l0, l1, fl = _axis(lon_deg, 0.0, DLON_DEG, nl, True)
    acc = 0.0
    for it in range(2):
        wt = ft if it else 1.0 - ft
        t = t1 if it else t0
        for ia in range(2):
            wa = fa if ia else 1.0 - fa
            a = a1 if ia else a0
            for ib in range(2):
                wb = fb if ib else 1.0 - fb
                b = b1 if ib else b0
                base = offset + ((t * na + a) * nb + b) * nl
                acc += wt * wa * wb * ((1.0 - fl) * grid[base + l0] + fl * grid[base + l1])
    return math.exp(acc)
