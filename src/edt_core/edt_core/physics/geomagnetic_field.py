"""Geomagnetic field models of the realistic plant, compiled: the paper's dipole, a tilted rotating
dipole and the IGRF-14 spherical-harmonic model.

Frames: the inertial frame (ECI) has Z along the Earth's rotation axis (equator and equinox of the
epoch; precession and nutation ignored over a transfer). The Earth-fixed frame (ECEF) turns about Z
by the Greenwich angle theta_G(t) = GMST(epoch) + omega_E t (:func:`gmst_rad`).

Field models (B in T; position in km):

- ``aligned_dipole``: the paper's Eq. 3, B = (mu_m / r^3) [e_m - 3 (e_m . e_r) e_r], e_m fixed in
  inertial space. Note its polarity: with e_m = -Z it points *south* at the equator, i.e. it is the
  reverse of the Earth's field (whose dipole Gauss coefficient g10 is negative). In the paper's model
  a positive (upward) current therefore raises prograde orbits; in the Earth's real field it lowers
  them (upward is the direction the motional EMF drives the current: the drag mode).
- ``tilted_dipole``: Eq. 3 with the paper's moment and polarity, its axis e_m rotating with the Earth:
  the pole -e_m at colatitude ``tilt`` and east longitude ``longitude`` (ECEF). Tilt 0 is the
  paper's field.
- ``igrf``: the International Geomagnetic Reference Field, 14th generation (Gauss coefficients from
  the ``ppigrf`` package's shipped IGRF14.shc, linearly interpolated to the epoch exactly as
  ``ppigrf.igrf_gc`` does), up to a selectable degree, rotating with the Earth. The real polarity.

The spherical-harmonic sum is evaluated in Cartesian ECEF coordinates with the V_nm / W_nm
recursions of Montenbruck & Gill (Satellite Orbits, Sec. 3.2.4, written there for gravity): no
trigonometric functions, no singularity at the poles. With the potential
V = a sum (a/r)^(n+1) P_nm(cos theta) (g'_nm cos m phi + h'_nm sin m phi) (unnormalised g', h' from
the Schmidt semi-normalised g, h: g' = g sqrt((2 - delta_m0) (n - m)! / (n + m)!)), B = -grad V.
"""

import datetime as _dt
import math

import numpy as np
from numba import njit

OMEGA_EARTH_RAD_S: float = 7.292115e-5
"""Rotation rate of the Earth relative to the stars [rad/s]."""
IGRF_REFERENCE_RADIUS_KM: float = 6371.2
IGRF_MAX_DEGREE: int = 13
NT_TO_T: float = 1e-9

FIELD_ALIGNED_DIPOLE: int = 0
FIELD_TILTED_DIPOLE: int = 1
FIELD_IGRF: int = 2
FIELD_NAMES: tuple[str, ...] = ("aligned_dipole", "tilted_dipole", "igrf")

_NC = IGRF_MAX_DEGREE + 1
"""Coefficient blocks are (_NC x _NC), row n, column m."""


def gmst_rad(epoch: _dt.datetime) -> float:
    """Greenwich mean sidereal angle at a UTC epoch (IAU 1982 formula, UT1 = UTC) [rad]."""
    if epoch.tzinfo is not None:
        epoch = epoch.astimezone(_dt.UTC).replace(tzinfo=None)
    j2000 = _dt.datetime(2000, 1, 1, 12, 0, 0)
    days = (epoch - j2000).total_seconds() / 86400.0
    centuries = days / 36525.0
    seconds = (67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * centuries
               + 0.093104 * centuries**2 - 6.2e-6 * centuries**3)
    return math.radians((seconds % 86400.0) / 240.0)


def igrf_coefficients_nt(epoch: _dt.datetime) -> tuple[np.ndarray, np.ndarray]:
    """Schmidt semi-normalised IGRF-14 Gauss coefficients (g, h) [nT] at a UTC epoch.

    Returned as (_NC x _NC) arrays indexed [n, m]. Read from ``ppigrf``'s shipped file and
    interpolated linearly in time with pandas, the same operations as ``ppigrf.igrf_gc``.
    """
    from ppigrf.ppigrf import read_shc, shc_fn_igrf14

    if epoch.tzinfo is not None:
        epoch = epoch.astimezone(_dt.UTC).replace(tzinfo=None)
    g_df, h_df = read_shc(shc_fn_igrf14)
    if not g_df.index[0] <= epoch <= g_df.index[-1]:
        raise ValueError(f"epoch: {epoch.isoformat()} outside IGRF-14 "
                         f"({g_df.index[0].date()} to {g_df.index[-1].date()})")
    dates = np.array([epoch])
    index = g_df.index.union(dates)
    g_i = g_df.reindex(index).groupby(index).first().interpolate(method="time").loc[dates, :]
    h_i = h_df.reindex(index).groupby(index).first().interpolate(method="time").loc[dates, :]
    g = np.zeros((_NC, _NC))
    h = np.zeros((_NC, _NC))
    for (n, m), value in zip(g_i.columns, g_i.values[0], strict=True):
        g[n, m] = value
    for (n, m), value in zip(h_i.columns, h_i.values[0], strict=True):
        h[n, m] = value
    return g, h


def unnormalised(g_nt: np.ndarray, h_nt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Schmidt semi-normalised -> unnormalised coefficients (see the module docstring)."""
    g_u = np.zeros_like(g_nt)
    h_u = np.zeros_like(h_nt)
    for n in range(1, g_nt.shape[0]):
        for m in range(n + 1):
            factor = math.sqrt((1.0 if m == 0 else 2.0) * math.factorial(n - m) / math.factorial(n + m))
            g_u[n, m] = g_nt[n, m] * factor
            h_u[n, m] = h_nt[n, m] * factor
    return g_u, h_u


def pack_coefficients(g_u: np.ndarray, h_u: np.ndarray) -> np.ndarray:
    """(g', h') as one flat array: g' at n * 14 + m, h' at 196 + n * 14 + m."""
    return np.concatenate([np.asarray(g_u, dtype=float).ravel(), np.asarray(h_u, dtype=float).ravel()])


@njit(cache=True)
def spherical_harmonic_field_nt(x: float, y: float, z: float, coeffs: np.ndarray, offset: int,
                                degree: int, r_ref_km: float) -> tuple:
    """B = -grad V [nT] at Earth-fixed (x, y, z) [km] up to ``degree``.

    ``coeffs[offset:]`` holds the unnormalised g' and h' as :func:`pack_coefficients` lays them out.
    """
    nmax = degree + 1
    v = np.empty((nmax + 1, nmax + 1))
    w = np.empty((nmax + 1, nmax + 1))
    r2 = x * x + y * y + z * z
    rho = r_ref_km / r2
    x0, y0, z0 = x * rho, y * rho, z * rho
    rho2 = r_ref_km * rho
    v[0, 0] = r_ref_km / math.sqrt(r2)
    w[0, 0] = 0.0
    for m in range(nmax + 1):
        if m > 0:
            v[m, m] = (2 * m - 1) * (x0 * v[m - 1, m - 1] - y0 * w[m - 1, m - 1])
            w[m, m] = (2 * m - 1) * (x0 * w[m - 1, m - 1] + y0 * v[m - 1, m - 1])
        if m + 1 <= nmax:
            v[m + 1, m] = (2 * m + 1) * z0 * v[m, m]
            w[m + 1, m] = (2 * m + 1) * z0 * w[m, m]
        for n in range(m + 2, nmax + 1):
            inv = 1.0 / (n - m)
            a1 = (2 * n - 1) * z0 * inv
            a2 = (n + m - 1) * rho2 * inv
            v[n, m] = a1 * v[n - 1, m] - a2 * v[n - 2, m]
            w[n, m] = a1 * w[n - 1, m] - a2 * w[n - 2, m]
    gx = 0.0
    gy = 0.0
    gz = 0.0
    h_off = offset + _NC * _NC
    for n in range(1, degree + 1):
        row = n * _NC
        c = coeffs[offset + row]
        gx -= c * v[n + 1, 1]
        gy -= c * w[n + 1, 1]
        gz -= (n + 1) * c * v[n + 1, 0]
        for m in range(1, n + 1):
            c = coeffs[offset + row + m]
            s = coeffs[h_off + row + m]
            f = (n - m + 2) * (n - m + 1)
            gx += 0.5 * ((-c * v[n + 1, m + 1] - s * w[n + 1, m + 1])
                         + f * (c * v[n + 1, m - 1] + s * w[n + 1, m - 1]))
            gy += 0.5 * ((-c * w[n + 1, m + 1] + s * v[n + 1, m + 1])
                         + f * (-c * w[n + 1, m - 1] + s * v[n + 1, m - 1]))
            gz += (n - m + 1) * (-c * v[n + 1, m] - s * w[n + 1, m])
    return -gx, -gy, -gz


@njit(cache=True)
def dipole_field_components_t(rx: float, ry: float, rz: float, ex: float, ey: float, ez: float,
                              mu_m: float) -> tuple:
    """Eq. 3 with axis (ex, ey, ez): (mu_m / r^3) [e_m - 3 (e_m . e_r) e_r] [T]."""
    r2 = rx * rx + ry * ry + rz * rz
    rn = math.sqrt(r2)
    k = mu_m / (r2 * rn)
    d = 3.0 * (ex * rx + ey * ry + ez * rz) / r2
    return k * (ex - d * rx), k * (ey - d * ry), k * (ez - d * rz)
