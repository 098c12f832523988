"""The engine's control steps between two flight-software events, in one compiled call.

:func:`fly_stretch` runs, step after step, what one pass of the engine's loop does when the
guidance has nothing to do (``edt_tools.flight.engine``), on the same compiled primitives the
Python objects call:

- the sensor's measurement (``physics.navigation.NavigationSensor.measure``: the truth plus the
  bias plus ``Generator.standard_normal(6)`` times the sigmas, then ``Generator.random()`` for the
  dropout, drawn from the sensor's own numpy Generator) and its elements
  (``elements.rotated_state_elements``);
- the supply's telemetry into the fit of (R, k, b) and the fitted values the controller clips
  with (``guidance.law.supply_estimate``'s ``take_telemetry``, ``fitted_supply``: solved again
  only when the telemetry changed the sums, on the ``SupplyEstimate``'s own arrays);
- the controller's command of the law in hand (``CurrentController.command``: Eq. 11 sampled, its
  mean-perigee form, or the costate law, clipped into the band of ``tether_circuit.clip_current``);
- with a librating truth, the loop's libration part (``libration_flight.LibrationLoop.command_a``):
  the attitude the flight software holds (the truth's, or the attitude sensor's measurement,
  ``attitude_sensor.take_attitude``: the truth plus ``Generator.standard_normal(4)`` times the
  sigmas every period, held between, from the sensor's own Generator), the command shaped to it
  within the envelope with the withheld current summed (``libration_shaping.shape_current_a``),
  and the truth's attitude recorded (``libration_flight.record_attitude``: the largest angles,
  the series' samples);
- the truth's step (``TetherPlant.supply``, ``supply_power_w`` and ``step_sampled``: the clip of
  the truth's supply, with an ionosphere the plasma's cap along the EMF (the supply aiding within
  its power limit), the power the supply spends and the electron density it was capped at
  (``plasma_environment.available_current_a``, ``supply_power_on_plasma_w``,
  ``electron_density_m3`` on the plant's IRI grid), and the DOP853 ``integrate``, whose
  right-hand side caps and drags on the same ``env``; a librating truth's EMF along the tether,
  ``libration.libration_emf_and_field``, and its 10-float state of orbit and attitude), and the
  figures the engine keeps of it (``realistic_result``'s ``add_power_step`` and
  ``add_step_currents`` on the ``PowerStats``' own arrays).

The arithmetic is that of the Python objects, operation for operation (CPython's ``min``/``max``
as ``python_min_max``'s), so the flight is bit-identical to the loop in Python. The
stretch ends before the first step it must not fly: the guidance's next event, a stop (time out,
re-entry), a step whose measurement is a propagation between fixes (Python flies it), a full
buffer. Units: ns and s of sim time, km, km/s, A, V, W, ohm.
"""

import math

import numpy as np
from edt_core.guidance.law.costate_law import costate_current_a
from edt_core.guidance.law.current_controller import circuit_command
from edt_core.guidance.law.current_law import sampled_current_a
from edt_core.guidance.law.law import costate_perigee_rad
from edt_core.guidance.law.libration_shaping import shape_current_a
from edt_core.guidance.law.mean_perigee_law import sampled_mean_perigee_law_a
from edt_core.guidance.law.supply_estimate import fitted_supply, take_telemetry
from edt_core.physics import dop853
from edt_core.physics.attitude_sensor import take_attitude
from edt_core.physics.elements import rotated_state_elements
from edt_core.physics.environment import ENV_OMEGA, ENV_SIZE, ENV_THETA0, emf_and_field, plasma_rate_rad_s
from edt_core.physics.libration import libration_emf_and_field
from edt_core.physics.orbit_checks import perigee_altitude_km
from edt_core.physics.plasma_environment import (
    available_current_a,
    electron_density_m3,
    supply_power_on_plasma_w,
)
from edt_core.physics.python_min_max import py_max, py_min
from edt_core.physics.sim_time import NS_PER_S
from edt_core.physics.tether_circuit import BOUND_PLASMA, clip_current, supply_power_w
from numba import njit

from edt_tools.flight.libration_flight import record_attitude
from edt_tools.flight.realistic_result import add_power_step, add_step_currents

FORM_EQ11, FORM_MEAN_PERIGEE, FORM_COSTATE = 0, 1, 2
"""The law's form (``law.LawForm``) as the kernel reads it."""
AT_EVENT, STOPPED, PYTHON_STEP, FULL = 0, 1, 2, 3
"""Why :func:`fly_stretch` returned: the guidance's next event is due; the next step stops the
flight; the next step's measurement propagates the last fix; the buffers are full."""

# indices of the small state arrays (read and written back by ``stretch.CompiledSteps``)
P_T_S, P_H_S, P_OHMIC = 0, 1, 2          # plant floats: time [s], next step [s], I^2 dt [A^2 s]
P_RHS = 0                                 # plant ints: right-hand-side evaluations
L_CURRENT, L_EMF, L_POWER, L_DENSITY = 0, 1, 2, 3  # lockstep floats: the flown current, V_emf, power, N_e
L_STEP, L_T_NS, L_BOUND = 0, 1, 2         # lockstep ints: pending step, its time [ns], bound
S_NEXT_FIX, S_LAST_T = 0, 1               # sensor floats: next fix [s], last fix's time [s]
S_FIXES, S_DROPOUTS, S_HAS_LAST = 0, 1, 2  # sensor ints
R_MAX_CURRENT = 0                         # result floats: the largest |I| flown [A]
R_STEPS = 0                               # result ints: the steps flown


@njit(cache=True)
def fly_stretch(until_ns: int, max_flight_s: float, min_perigee_altitude_km: float, mu: float,
                dt_ns: int, dt_s: float,
                state: np.ndarray, plant_f: np.ndarray, plant_i: np.ndarray, params: np.ndarray,
                env: np.ndarray, circuit_env: np.ndarray, rotation: np.ndarray, rtol: float, atol: float,
                no_law: np.ndarray, truth_resistance_ohm: float, truth_limit_a: float,
                truth_power_limit_w: float,
                flown_f: np.ndarray, flown_i: np.ndarray,
                sensing: bool, rng: np.random.Generator, sigma: np.ndarray, bias: np.ndarray,
                last_fix: np.ndarray, sensor_f: np.ndarray, sensor_i: np.ndarray, fix_period_s: float,
                dropout_probability: float, hold: bool,
                form: int, x_a: np.ndarray, gain: float, limit_a: float, argp_ref_rad: float,
                argp_rate_rad_s: float, t_start_s: float, costates: np.ndarray, nodal: bool,
                costate_mean_perigee: bool,
                model_params: np.ndarray, model_env: np.ndarray, with_emf: bool,
                model_power_limit_w: float, model_resistance_ohm: float,
                fitting: bool, information: np.ndarray, weighted: np.ndarray, fit_counts: np.ndarray,
                fit_last_t_s: np.ndarray, fit_last_state: np.ndarray, prior_information: np.ndarray,
                prior_rhs: np.ndarray, fit_solved: np.ndarray,
                realistic: bool, power_sums: np.ndarray, power_counts: np.ndarray, power_limit_w: float,
                result_f: np.ndarray, result_i: np.ndarray,
                librating: bool, attitude: np.ndarray, full_state: np.ndarray,
                attitude_sensing: bool, attitude_rng: np.random.Generator, attitude_sigma: np.ndarray,
                attitude_period_s: float, attitude_held: np.ndarray, attitude_times: np.ndarray,
                shaping: bool, shaper_params: np.ndarray, shaper_env: np.ndarray, pitch_limit_rad: float,
                roll_limit_rad: float, moment_sign: float, onset: float, stop: float,
                shaper_sums: np.ndarray, libration_figures: np.ndarray, series_period_s: float,
                series: np.ndarray,
                fix_t_s: np.ndarray, fix_states: np.ndarray, fitted: np.ndarray,
                commands: np.ndarray) -> tuple:
    """Fly control steps from the pending one until the first the stretch must not fly; every
    array argument is the objects' state, updated in place. Returns (steps flown, fixes taken,
    series samples taken, why it returned: ``AT_EVENT``, ``STOPPED``, ``PYTHON_STEP``, ``FULL``).

    Per step ``k``: ``fix_t_s``/``fix_states`` get the fix taken (in order, ``fixes`` of them),
    ``fitted[k]`` the (R, k, b) the controller clipped with, ``commands[k]`` its command [A] (the
    shaped one with an envelope); a librating step sampled for the series adds a row
    (t [s], the truth's pitch and roll [rad], the nominal and the shaped command [A]) to
    ``series``. ``librating``: ``state`` is the orbit, ``attitude`` the truth's [pitch, roll, their
    rates] and ``full_state`` the integrator's 10 floats (a work array)."""
    n = 0
    n_fix = 0
    n_series = 0
    while True:
        t_ns = flown_i[L_T_NS]
        if t_ns >= until_ns:
            return n, n_fix, n_series, AT_EVENT
        t_plant = plant_f[P_T_S]
        truth_elements = rotated_state_elements(rotation, state, mu)
        if t_ns / NS_PER_S > max_flight_s or t_plant > max_flight_s:
            return n, n_fix, n_series, STOPPED
        if perigee_altitude_km(truth_elements[0], truth_elements[1]) < min_perigee_altitude_km:
            return n, n_fix, n_series, STOPPED
        if n >= commands.size:
            return n, n_fix, n_series, FULL
        t_s = t_ns / NS_PER_S
        due = sensing and t_s >= sensor_f[S_NEXT_FIX] - 1e-9
        if sensing and not due and not hold:
            return n, n_fix, n_series, PYTHON_STEP
        step = flown_i[L_STEP]
        # what the flight software sees (``lockstep.observe``)
        if sensing:
            fresh = False
            if due:
                noise = rng.standard_normal(6) * sigma
                lost = rng.random() < dropout_probability
                if lost and sensor_i[S_HAS_LAST] == 1:
                    sensor_i[S_DROPOUTS] += 1
                else:
                    last_fix[:] = state + bias + noise
                    sensor_f[S_LAST_T] = t_s
                    sensor_i[S_FIXES] += 1
                    sensor_i[S_HAS_LAST] = 1
                    fresh = True
                start = t_s if sensor_f[S_NEXT_FIX] == -math.inf else sensor_f[S_NEXT_FIX]
                sensor_f[S_NEXT_FIX] = start + fix_period_s
            if not (hold or fresh):
                raise RuntimeError("fly_stretch: a lost fix needs the Kepler propagation (not compiled)")
            seen = last_fix.copy()
            elements = rotated_state_elements(rotation, seen, mu)
            if fresh:
                fix_t_s[n_fix] = t_s
                fix_states[n_fix, :] = seen
                n_fix += 1
        else:
            seen = state.copy()
            elements = truth_elements
        # the supply's telemetry of the period that ended here and the fit the controller clips
        # with (``SupplyEstimate.take``, ``fitted``)
        if fitting:
            take_telemetry(information, weighted, fit_counts, fit_last_t_s, fit_last_state, step, t_s,
                           seen, flown_f[L_CURRENT], flown_f[L_POWER], model_params, model_env)
            r_ohm, scale, bias_v = fitted_supply(information, weighted, fit_counts, prior_information,
                                                 prior_rhs, fit_solved, model_resistance_ohm)
        else:
            r_ohm, scale, bias_v = model_resistance_ohm, 1.0, 0.0
        fitted[n, 0] = r_ohm
        fitted[n, 1] = scale
        fitted[n, 2] = bias_v
        # the controller's command (``CurrentController.command``)
        if form == FORM_COSTATE:
            perigee_rad = costate_perigee_rad(costate_mean_perigee, argp_ref_rad, argp_rate_rad_s, t_start_s,
                                              t_s)  # ``Law.perigee_rad``
            unclipped, _s, emf = costate_current_a(costates, gain, seen, t_s, model_params, model_env, r_ohm,
                                                   limit_a, model_power_limit_w, nodal, scale, bias_v,
                                                   perigee_rad)
            current = clip_current(unclipped, emf, r_ohm, limit_a, model_power_limit_w)[0]
        else:
            if form == FORM_MEAN_PERIGEE:
                law_a, unclipped = sampled_mean_perigee_law_a(x_a, elements, t_s, dt_s, limit_a, argp_ref_rad,
                                                              argp_rate_rad_s, t_start_s)
            else:
                law_a, unclipped = sampled_current_a(x_a, elements, dt_s, limit_a, gain)
            current = circuit_command(law_a, unclipped, seen, t_s, model_params, model_env, with_emf, r_ohm,
                                      limit_a, model_power_limit_w, scale, bias_v)[0]
        # the librating truth's part (``libration_flight.LibrationLoop.command_a``): the attitude
        # the flight software holds, the command shaped with it, the truth's attitude recorded
        if librating:
            if attitude_sensing:
                take_attitude(t_s, attitude, attitude_rng, attitude_sigma, attitude_period_s, attitude_held,
                              attitude_times)
                measured = attitude_held.copy()
            else:
                measured = attitude.copy()
            nominal = current
            if shaping:
                current = shape_current_a(nominal, seen, measured, t_s, dt_s, shaper_params, shaper_env,
                                          pitch_limit_rad, roll_limit_rad, moment_sign, onset, stop,
                                          shaper_sums)
            if record_attitude(libration_figures, t_s, attitude[0], attitude[1], series_period_s):
                series[n_series, 0] = t_s
                series[n_series, 1] = attitude[0]
                series[n_series, 2] = attitude[1]
                series[n_series, 3] = nominal
                series[n_series, 4] = current
                n_series += 1
        if not math.isfinite(current):
            raise RuntimeError("fly_stretch: the controller commanded a non-finite current")
        commands[n] = current
        # the truth's supply and step (``TetherPlant.supply``, ``step_sampled``)
        if librating:
            full_state[:6] = state
            full_state[6:] = attitude
            emf_truth, bx, by, bz = libration_emf_and_field(full_state, t_plant, params, env)
        elif env.size > 1:
            emf_truth, bx, by, bz = emf_and_field(state, t_plant, params, circuit_env)
        else:
            emf_truth, bx, by, bz = 0.0, 0.0, 0.0, 0.0
        flown, bound = clip_current(current, emf_truth, truth_resistance_ohm, truth_limit_a,
                                    truth_power_limit_w)
        if env.size > ENV_SIZE:  # the plasma's cap on the passive current (``circuit_env`` is ``env``)
            capped = available_current_a(flown, state, t_plant, params, env, ENV_SIZE, env[ENV_THETA0],
                                         env[ENV_OMEGA], plasma_rate_rad_s(env), bx, by, bz,
                                         truth_power_limit_w)
            if capped != flown:
                flown, bound = capped, BOUND_PLASMA
            flown_f[L_DENSITY] = electron_density_m3(state, t_plant, env, ENV_SIZE, env[ENV_THETA0],
                                                     env[ENV_OMEGA])
            power = supply_power_on_plasma_w(flown, emf_truth, truth_resistance_ohm, state, t_plant, params,
                                             env, ENV_SIZE, env[ENV_THETA0], env[ENV_OMEGA],
                                             plasma_rate_rad_s(env), bx, by, bz)
        else:
            power = supply_power_w(flown, emf_truth, truth_resistance_ohm)
        held = py_min(py_max(current, -truth_limit_a), truth_limit_a)
        y, h_s, nfev, _max_current, energy = dop853.integrate(full_state if librating else state, t_plant,
                                                              t_plant + dt_s, plant_f[P_H_S], rtol, atol,
                                                              params, no_law, dop853.MODE_SAMPLED, held,
                                                              rotation, 1.0, env)
        if not truth_power_limit_w < math.inf:
            energy = held * held * dt_s
        if librating:
            state[:] = y[:6]
            attitude[:] = y[6:]
        else:
            state[:] = y
        plant_f[P_T_S] = t_plant + dt_s
        plant_f[P_H_S] = h_s
        plant_i[P_RHS] += nfev
        plant_f[P_OHMIC] += energy
        flown_f[L_CURRENT] = flown
        flown_f[L_EMF] = emf_truth
        flown_f[L_POWER] = power
        flown_i[L_BOUND] = bound
        flown_i[L_STEP] = step + 1
        flown_i[L_T_NS] = t_ns + dt_ns
        # the engine's figures of the step (``PowerStats.add``, ``add_currents``)
        if realistic:
            add_power_step(power_sums, power_counts, power_limit_w, power, emf_truth, bound,
                           abs(current) - abs(flown))
            add_step_currents(power_sums, current, flown)
        result_f[R_MAX_CURRENT] = py_max(result_f[R_MAX_CURRENT], abs(flown))
        result_i[R_STEPS] += 1
        n += 1
