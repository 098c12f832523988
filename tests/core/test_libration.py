"""The librating tether of the truth (docs/libration.md): small-angle frequencies, the Jacobi
integral, the growth under a constant current, and the force, EMF and torques at random attitudes.

Truth: the frequencies sqrt(3) n and 2 n of the linearised circular-orbit equations; the Jacobi
integral (L7) written out here; the issue's circular-orbit equations in tau = n t with the dipole's
orbit-frame components, integrated here with scipy; the attitude built by rotations
(scipy.spatial.transform) and the force, EMF and virtual work computed from it here.
"""

import math

import numpy as np
import pytest
from edt_core.physics import dop853
from edt_core.physics.elements import elements_from_degrees
from edt_core.physics.environment import Environment
from edt_core.physics.libration import Libration, MassDistribution
from edt_core.physics.plant import TetherPlant, Vehicle
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

MU = 398600.4418
MU_M_T_M3 = 8.0e15
A_KM = 7000.0
N = math.sqrt(MU / A_KM**3)
PERIOD_S = 2.0 * math.pi / N


def _plant(i_deg: float, attitude: tuple, masses: MassDistribution, tol: float = 1e-10) -> TetherPlant:
    el = elements_from_degrees(A_KM, 0.0, i_deg, 0.0, 0.0, 0.0)
    lib = Libration(masses, *attitude)
    return TetherPlant(el, Vehicle(mass_kg=masses.mass_kg), rtol=tol, atol=tol, libration=lib)


def _fly(plant: TetherPlant, duration_s: float, step_s: float, current_a: float = 0.0) -> tuple:
    times, att = [], []
    for _ in range(int(round(duration_s / step_s))):
        plant.step_sampled(step_s, current_a)
        times.append(plant.t_s)
        att.append(plant.attitude.copy())
    return np.array(times), np.array(att)


def _frequency_rad_s(t: np.ndarray, x: np.ndarray) -> float:
    """From the upward zero crossings (linear interpolation between samples)."""
    k = np.where((x[:-1] < 0.0) & (x[1:] >= 0.0))[0]
    tc = t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k])
    return 2.0 * math.pi * (len(tc) - 1) / (tc[-1] - tc[0])


MASSES = MassDistribution(1000.0, tip_mass_kg=50.0, tether_mass_kg=20.0)


def test_small_angle_frequencies_are_sqrt3_n_and_2n():
    pitch = _plant(30.0, (1e-3, 0.0, 0.0, 0.0), MASSES)
    t, att = _fly(pitch, 10.0 * PERIOD_S, 20.0)
    assert _frequency_rad_s(t, att[:, 0]) / (math.sqrt(3.0) * N) == pytest.approx(1.0, abs=1e-4)
    roll = _plant(30.0, (0.0, 1e-3, 0.0, 0.0), MASSES)
    t, att = _fly(roll, 10.0 * PERIOD_S, 20.0)
    assert _frequency_rad_s(t, att[:, 1]) / (2.0 * N) == pytest.approx(1.0, abs=1e-4)


def _jacobi(att: np.ndarray) -> np.ndarray:
    """(L7) over J: cos^2 b (a'^2 - n^2) + b'^2 - 3 n^2 cos^2 b cos^2 a (times 1/2)."""
    a, b, ad, bd = att.T
    cb2 = np.cos(b) ** 2
    return 0.5 * (cb2 * (ad**2 - N**2) + bd**2 - 3.0 * N**2 * cb2 * np.cos(a) ** 2)


def _jacobi_drift(tol: float) -> tuple[float, float]:
    """(max relative change of H over 100 orbits, max |pitch|) at the integrator tolerance ``tol``."""
    plant = _plant(30.0, (0.4, 0.3, 0.2 * N, -0.3 * N), MASSES, tol)
    h0 = _jacobi(plant.attitude[None, :])[0]
    _, att = _fly(plant, 100.0 * PERIOD_S, PERIOD_S / 4.0)
    return float(np.max(np.abs(_jacobi(att) - h0)) / abs(h0)), float(np.max(np.abs(att[:, 0])))


def test_jacobi_integral_is_conserved_over_100_orbits():
    """To the integrator's tolerance: within 100 orbits' worth of the plant's rtol = atol = 1e-10,
    and a hundredth of the tolerance cuts the change by more than ten (DOP853's eighth order)."""
    drift, max_pitch = _jacobi_drift(1e-10)
    assert max_pitch > 0.3  # a large libration, not a rest
    assert drift < 100.0 * 1e-9
    assert _jacobi_drift(1e-12)[0] < drift / 10.0


def _issue_equations(tau: float, s: np.ndarray, i_rad: float, q_scale: float) -> list:
    """The issue's circular-orbit equations in tau = n t, with Q_q / (m* L^2 n^2) from the dipole's
    orbit-frame components at argument of latitude tau (B_r = 2 k sin i sin u, B_t = -k sin i cos u,
    B_h = -k cos i; the paper's axis e_m = -Z)."""
    al, be, ad, bd = s
    k = MU_M_T_M3 / (A_KM * 1e3) ** 3
    b_vec = np.array([2.0 * k * math.sin(i_rad) * math.sin(tau), -k * math.sin(i_rad) * math.cos(tau),
                      -k * math.cos(i_rad)])
    ca, sa, cb, sb = math.cos(al), math.sin(al), math.cos(be), math.sin(be)
    u = np.array([cb * ca, cb * sa, sb])
    cross = np.cross(u, b_vec)
    qa = q_scale * cross @ np.array([-cb * sa, cb * ca, 0.0]) / N**2
    qb = q_scale * cross @ np.array([-sb * ca, -sb * sa, cb]) / N**2
    return [ad, bd, 2.0 * bd * (1.0 + ad) * math.tan(be) - 3.0 * sa * ca + qa / cb**2,
            -sb * cb * ((1.0 + ad) ** 2 + 3.0 * ca**2) + qb]


def _amplitudes(t_orbits: np.ndarray, x: np.ndarray, windows: list) -> list:
    return [float(np.max(np.abs(x[(t_orbits >= lo) & (t_orbits < hi)]))) for lo, hi in windows]


def test_constant_current_in_an_inclined_orbit_pumps_the_libration():
    """3 A on a tether hanging from a heavy body (the orbit barely moves): the pitch amplitude of
    orbits 60-65 is far above that of the first five, as the issue's equations integrated here
    give it."""
    masses = MassDistribution(1.0e6, tip_mass_kg=50.0)
    current = 3.0
    plant = _plant(30.0, (0.0, 0.0, 0.0, 0.0), masses)
    t, att = _fly(plant, 65.0 * PERIOD_S, 60.0, current)
    q_scale = current * masses.moment_fraction / masses.reduced_mass_kg
    ref = solve_ivp(_issue_equations, (0.0, 65.0 * 2.0 * math.pi), [0.0, 0.0, 0.0, 0.0],
                    args=(math.radians(30.0), q_scale), rtol=1e-11, atol=1e-12, max_step=0.05)
    windows = [(0.0, 5.0), (60.0, 65.0)]
    plant_amp = _amplitudes(t / PERIOD_S, att[:, 0], windows)
    ref_amp = _amplitudes(ref.t / (2.0 * math.pi), ref.y[0], windows)
    assert plant_amp[1] > 2.0 * plant_amp[0]
    assert plant_amp == pytest.approx(ref_amp, rel=0.03)


def _u_by_rotations(r: np.ndarray, v: np.ndarray, alpha: float, beta: float) -> np.ndarray:
    """e_r turned by alpha about the orbit normal, then by beta towards the normal."""
    e_r = r / np.linalg.norm(r)
    e_h = np.cross(r, v) / np.linalg.norm(np.cross(r, v))
    w = Rotation.from_rotvec(alpha * e_h).apply(e_r)
    axis = np.cross(w, e_h)
    return Rotation.from_rotvec(beta * axis / np.linalg.norm(axis)).apply(w)


def _dipole_t(r_km: np.ndarray) -> np.ndarray:
    e_m = np.array([0.0, 0.0, -1.0])
    rn = np.linalg.norm(r_km) * 1e3
    e_r = r_km / np.linalg.norm(r_km)
    return MU_M_T_M3 / rn**3 * (e_m - 3.0 * (e_m @ e_r) * e_r)


def test_force_emf_and_torques_along_u_at_random_attitudes():
    """Two end masses (m* = m_b m_t / m, c = m_t / m) at random orbits, attitudes and currents."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        m_b, m_t = rng.uniform(200.0, 2000.0), rng.uniform(10.0, 300.0)
        masses = MassDistribution(m_b + m_t, tip_mass_kg=m_t)
        alpha, beta = rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)
        i_deg, nu_deg, current = rng.uniform(0.0, 90.0), rng.uniform(0.0, 360.0), rng.uniform(-5.0, 5.0)
        el = elements_from_degrees(A_KM, 0.1, i_deg, 20.0, 40.0, nu_deg)
        plant = TetherPlant(el, Vehicle(mass_kg=m_b + m_t), environment=Environment(),
                            libration=Libration(masses, alpha, beta, 1e-4, -2e-4))
        y = plant.full_state
        r, v = y[:3], y[3:6]
        u = _u_by_rotations(r, v, alpha, beta)
        b = _dipole_t(r)
        out_i, out_0 = np.zeros(10), np.zeros(10)
        for out, amps in ((out_i, current), (out_0, 0.0)):
            dop853._rhs(y, out, plant.params, np.zeros(5), dop853.MODE_SAMPLED, amps, plant.rotation,
                        1.0, 0.0, plant.env)
        # force: L I u x B / m (km, A, T, kg -> km/s^2 with L in km: 1e3 m * 1e-3 km/m)
        force = 15.0 * current * np.cross(u, b) / masses.mass_kg
        np.testing.assert_allclose(out_i[3:6] - out_0[3:6], force, rtol=1e-9, atol=1e-20)
        assert plant.emf_v() == pytest.approx(15e3 * np.cross(v * 1e3, b) @ u, rel=1e-9)
        # torques: virtual work of a uniform current, Phi = I L^2 (1/2 - c), over J = m* L^2
        c = m_t / (m_b + m_t)
        phi_over_j = current * (0.5 - c) / (m_b * m_t / (m_b + m_t))
        h = 1e-6
        du_da = (_u_by_rotations(r, v, alpha + h, beta) - _u_by_rotations(r, v, alpha - h, beta)) / (2 * h)
        du_db = (_u_by_rotations(r, v, alpha, beta + h) - _u_by_rotations(r, v, alpha, beta - h)) / (2 * h)
        q_a = phi_over_j * np.cross(u, b) @ du_da
        q_b = phi_over_j * np.cross(u, b) @ du_db
        # the force's along-track part also turns the orbit frame faster: theta'' gains f_t / r
        e_t = np.cross(np.cross(r, v), r)
        f_t_over_r = force @ (e_t / np.linalg.norm(e_t)) / np.linalg.norm(r)
        assert out_i[8] - out_0[8] == pytest.approx(q_a / math.cos(beta) ** 2 - f_t_over_r, rel=1e-6,
                                                    abs=1e-16)
        assert out_i[9] - out_0[9] == pytest.approx(q_b, rel=1e-6, abs=1e-16)


def test_mass_distribution_of_two_end_masses_and_a_bare_tether():
    two = MassDistribution(1000.0, tip_mass_kg=100.0)
    assert two.reduced_mass_kg == pytest.approx(900.0 * 100.0 / 1000.0)
    bare = MassDistribution(100.0, tether_mass_kg=100.0)  # a uniform rod: J = m L^2 / 12
    assert bare.reduced_mass_kg == pytest.approx(100.0 / 12.0)
    assert bare.moment_fraction == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ValueError, match="tip_mass_kg"):
        MassDistribution(1000.0)
    with pytest.raises(ValueError, match="exceed"):
        MassDistribution(100.0, tip_mass_kg=80.0, tether_mass_kg=30.0)


def _eccentric_pitch(nu: float, s: np.ndarray, e: float) -> list:
    """The planar pitch on an eccentric orbit in the true anomaly (' = d/dnu; e.g. Beletsky):
    (1 + e cos nu) a'' - 2 e sin nu (1 + a') + 3 sin a cos a = 0."""
    a, ad = s
    return [ad, (2.0 * e * math.sin(nu) * (1.0 + ad) - 3.0 * math.sin(a) * math.cos(a))
            / (1.0 + e * math.cos(nu))]


def test_planar_pitch_on_an_eccentric_orbit_follows_the_true_anomaly_equation():
    e, a_km = 0.1, 7500.0
    el = elements_from_degrees(a_km, e, 30.0, 0.0, 0.0, 0.0)
    p_km = a_km * (1.0 - e * e)
    nu_rate0 = math.sqrt(MU * p_km) / (a_km * (1.0 - e)) ** 2  # h / r^2 at perigee
    alpha0, dalpha_dnu0 = 0.3, -0.2
    plant = TetherPlant(el, Vehicle(mass_kg=MASSES.mass_kg),
                        libration=Libration(MASSES, alpha0, 0.0, dalpha_dnu0 * nu_rate0, 0.0))
    period = 2.0 * math.pi * math.sqrt(a_km**3 / MU)
    nus, alphas = [0.0], [alpha0]
    for _ in range(int(5 * period / 60.0)):
        plant.step_sampled(60.0, 0.0)
        nus.append(float(plant.elements[5]))
        alphas.append(float(plant.attitude[0]))
    nus = np.unwrap(nus)
    ref = solve_ivp(_eccentric_pitch, (0.0, nus[-1]), [alpha0, dalpha_dnu0], args=(e,), rtol=1e-12,
                    atol=1e-12, dense_output=True)
    assert np.max(np.abs(alphas)) > 0.3
    np.testing.assert_allclose(alphas, ref.sol(nus)[0], atol=1e-7)
