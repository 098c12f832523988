"""How the engine flies the control steps between the flight software's events.

The engine (``edt_tools.flight.engine.fly``) is given a factory of steppers (``steps``): at the top
of each pass of its loop it asks the stepper to fly what it can before the guidance's next event
(``Guidance.next_event_ns``), then flies one pass in Python (the event, a stop, a step the stepper
leaves to it). Two steppers:

- :class:`PythonSteps` flies nothing: every step is the engine's Python pass;
- :class:`CompiledSteps` flies the stretch in one compiled call
  (``stretch_kernel.fly_stretch``) on the state of the very objects the loop flies (the truth's
  plant with its attitude, the lockstep, the sensor and its Generator, the controller, the result's
  counts), read before the call and written back after it, and the arrays of the controller's
  supply fit, of the result's power figures and of the libration loop (its attitude sensor's held
  measurement and times, drawn from that sensor's own Generator; its shaper's sums; its largest
  angles and next sample), updated in place; the guidance is handed, in order, the fixes it keeps
  (``Guidance.remember``, ``Guidance.fix_memory_s``) and each fitted supply that changed
  (``Guidance.use_supply``), and the libration loop the series' samples the stretch took
  (``LibrationLoop.sample``).
  The flight is bit-identical to the Python passes (``tests/core/test_compiled_stretch.py``).

:func:`compiled_or_python` (the engine's default) gives :class:`CompiledSteps` where the kernel
covers the configuration: sampled current and a sensor whose lost fixes are held or never happen
(a fix propagated between fixes on Kepler's orbit is flown in Python, step by step). A truth with
an ionosphere or an atmosphere is covered: the kernel caps the supply's current with the plasma's
as ``TetherPlant.supply`` does, and its integrator drags and caps on the plant's own ``env`` (the
IRI and NRLMSIS grids). A librating truth is covered: the kernel integrates the orbit with the
dumbbell's attitude (the plant's 10-float state), takes the truth's EMF along the tether and runs
the loop's libration part (``libration_flight.LibrationLoop.command_a``: the attitude measured,
the command shaped to it within the envelope, the truth's attitude recorded).
"""

import math
from collections.abc import Callable

import numpy as np
from edt_core.guidance.guidance import Guidance
from edt_core.guidance.law.current_controller import CurrentController
from edt_core.guidance.law.law import LawForm
from edt_core.guidance.law.libration_shaping import LibrationShaper
from edt_core.guidance.law.supply_estimate import SupplyEstimate
from edt_core.physics.attitude_sensor import AttitudeSensor, AttitudeSensorConfig
from edt_core.physics.constants import MU_EARTH_KM3_S2
from edt_core.physics.lockstep import LockstepPlant
from edt_core.physics.navigation import Fix, NavigationSensor
from edt_core.physics.orbit_checks import MIN_PERIGEE_ALTITUDE_KM
from edt_core.physics.plant import TetherPlant

from edt_tools.flight import stretch_kernel as k
from edt_tools.flight.libration_flight import SERIES_PERIOD_S, LibrationLoop
from edt_tools.flight.realistic_result import PowerStats, RealisticResult
from edt_tools.flight.result import FlightResult

BUFFER_STEPS: int = 65_536
"""Steps one compiled call flies at most (the size of its per-step buffers) [-]."""
_FORMS = {LawForm.EQ11: k.FORM_EQ11, LawForm.MEAN_PERIGEE: k.FORM_MEAN_PERIGEE,
          LawForm.COSTATE: k.FORM_COSTATE}


class PythonSteps:
    """Every control step flown by the engine's Python pass."""

    def fly(self, t_ns: int, guidance: Guidance, max_flight_s: float) -> int:
        """Nothing flown: the sim time stays ``t_ns`` [ns]."""
        return t_ns


class CompiledSteps:
    """The control steps before the guidance's next event, flown by ``stretch_kernel.fly_stretch``.

    ``commands``: a list that gets every command the stretch flies [A] (a benchmark's record)."""

    def __init__(self, plant: TetherPlant, lockstep: LockstepPlant, sensor: NavigationSensor | None,
                 controller: CurrentController, result: FlightResult, commands: list | None = None,
                 libration: LibrationLoop | None = None) -> None:
        self.plant, self.lockstep, self.sensor = plant, lockstep, sensor
        self.controller, self.result = controller, result
        self.libration = libration
        self.commands = commands
        self.realistic = isinstance(result, RealisticResult)
        self.fix_t_s = np.zeros(BUFFER_STEPS)
        self.fix_states = np.zeros((BUFFER_STEPS, 6))
        self.fitted = np.zeros((BUFFER_STEPS, 3))
        self.flown = np.zeros(BUFFER_STEPS)
        self._no_law = np.zeros(5)
        self._idle_rng = np.random.default_rng(0)
        self._no_power = PowerStats()
        """A stand-in for the figures of a flight that keeps none (the kernel does not touch it)."""
        self._fit = controller.supply if controller.supply is not None else SupplyEstimate(controller.model)
        """The controller's supply fit, whose arrays the kernel updates in place (without a power
        limit a stand-in it does not touch)."""
        self.full_state = np.zeros(10)
        self.series = np.zeros((BUFFER_STEPS, 5))
        loop = libration
        self._attitude_sensor = (AttitudeSensor(AttitudeSensorConfig()) if loop is None or loop.sensor is None
                                 else loop.sensor)
        """The loop's attitude sensor, whose arrays and Generator the kernel updates in place (without
        one a stand-in it does not touch)."""
        self._shaper = (LibrationShaper(np.zeros(1), np.zeros(1), 1.0, 1.0)
                        if loop is None or loop.shaper is None else loop.shaper)
        """The loop's shaper, whose sums the kernel updates in place (without one a stand-in)."""
        self._libration_figures = np.zeros(3) if loop is None else loop.figures_now

    def fly(self, t_ns: int, guidance: Guidance, max_flight_s: float) -> int:
        """Fly the steps from ``t_ns`` the stretch may fly before ``guidance.next_event_ns``; the
        sim time reached [ns] (``t_ns`` if none)."""
        law = self.controller.law
        if law is None or guidance.finished or t_ns >= guidance.next_event_ns:
            return t_ns
        while True:
            why = self._call(guidance, law, max_flight_s)
            if why != k.FULL:
                return self.lockstep.t_ns

    def _call(self, guidance: Guidance, law, max_flight_s: float) -> int:
        plant, lockstep, sensor, controller = self.plant, self.lockstep, self.sensor, self.controller
        veh, model, supply, result = plant.vehicle, controller.model, controller.supply, self.result
        state = plant.state.copy()
        plant_f = np.array([plant.t_s, plant.step_size_s, plant.ohmic_energy_a2s])
        plant_i = np.array([plant.rhs_evaluations], dtype=np.int64)
        flown_f = np.array([lockstep.flown_current_a, lockstep.flown_emf_v, lockstep.flown_power_w,
                            lockstep.flown_density_m3])
        flown_i = np.array([lockstep.step, lockstep.t_ns, lockstep.flown_bound], dtype=np.int64)
        sensing = sensor is not None
        last_fix = np.zeros(6) if not sensing or sensor.last is None else sensor.last.state.copy()
        sensor_f = np.array([-math.inf, 0.0] if not sensing else
                            [sensor.next_fix_s, 0.0 if sensor.last is None else sensor.last.t_s])
        sensor_i = np.array([0, 0, 0] if not sensing else
                            [sensor.fixes, sensor.dropouts, int(sensor.last is not None)], dtype=np.int64)
        fitting = supply is not None
        fit = self._fit
        power = result.power if self.realistic else self._no_power
        result_f = np.array([result.max_abs_current_a])
        result_i = np.array([result.steps], dtype=np.int64)
        config = None if not sensing else sensor.config
        loop, librating = self.libration, plant.attitude is not None
        attitude = plant.attitude.copy() if librating else np.zeros(4)
        attitude_sensor, shaper = self._attitude_sensor, self._shaper
        n, n_fix, n_series, why = k.fly_stretch(
            guidance.next_event_ns, max_flight_s, MIN_PERIGEE_ALTITUDE_KM, MU_EARTH_KM3_S2,
            lockstep.dt_ns, lockstep.dt_s,
            state, plant_f, plant_i, plant.params, plant.env, plant.circuit_env, plant.rotation, plant.rtol,
            plant.atol, self._no_law, veh.resistance_ohm, veh.current_limit_a, veh.power_limit_w,
            flown_f, flown_i,
            sensing, self._idle_rng if not sensing else sensor.rng,
            np.zeros(6) if not sensing else sensor.sigma, np.zeros(6) if not sensing else sensor.bias,
            last_fix, sensor_f, sensor_i, 0.0 if not sensing else config.period_s,
            0.0 if not sensing else config.dropout_probability,
            sensing and config.propagation == "hold",
            _FORMS[law.form], np.asarray(law.x_a, dtype=float), float(law.gain), float(law.current_limit_a),
            float(law.argp_ref_rad), float(law.argp_rate_rad_s), law.t_start_s,
            np.asarray(law.costates, dtype=float), bool(law.costate_nodal),
            bool(law.costate_mean_perigee),
            model.params, model.env, controller.with_emf, controller.power_limit_w,
            float(model.resistance_ohm),
            fitting, fit.information, fit.weighted, fit.counts, fit.last_t_s, fit.last_state,
            fit.prior_information, fit.prior_rhs, fit.solved,
            self.realistic, power.sums, power.counts, veh.power_limit_w, result_f, result_i,
            librating, attitude, self.full_state,
            librating and loop.sensor is not None, attitude_sensor.rng, attitude_sensor.sigma,
            float(attitude_sensor.config.period_s), attitude_sensor.held, attitude_sensor.times,
            librating and loop.shaper is not None, shaper.params, shaper.env, shaper.pitch_limit_rad,
            shaper.roll_limit_rad, shaper.moment_sign, shaper.onset, shaper.stop, shaper.sums,
            self._libration_figures, SERIES_PERIOD_S, self.series,
            self.fix_t_s, self.fix_states, self.fitted, self.flown)
        plant.state = state
        if librating:
            plant.attitude = attitude
            for row in self.series[:n_series].tolist():
                loop.sample(*row)
        plant.t_s, plant.step_size_s, plant.ohmic_energy_a2s = map(float, plant_f)
        plant.rhs_evaluations = int(plant_i[0])
        (lockstep.flown_current_a, lockstep.flown_emf_v, lockstep.flown_power_w,
         lockstep.flown_density_m3) = map(float, flown_f)
        lockstep.step, lockstep.t_ns, lockstep.flown_bound = map(int, flown_i)
        if sensing:
            sensor.next_fix_s = float(sensor_f[k.S_NEXT_FIX])
            sensor.fixes, sensor.dropouts = int(sensor_i[k.S_FIXES]), int(sensor_i[k.S_DROPOUTS])
            if n:
                sensor.fresh = None
            if n_fix:
                sensor.last = self._hand_fixes(guidance, n_fix)
        self._hand_supply(guidance, n)
        result.max_abs_current_a = float(result_f[k.R_MAX_CURRENT])
        result.steps = int(result_i[k.R_STEPS])
        if self.commands is not None:
            self.commands.extend(map(float, self.flown[:n]))
        return why

    def _hand_fixes(self, guidance: Guidance, n_fix: int) -> Fix:
        """``guidance.remember`` of the fixes taken, in order, from the first it keeps
        (``Guidance.fix_memory_s`` before the last); the last fix."""
        times = self.fix_t_s[:n_fix]
        first = int(np.searchsorted(times, times[-1] - guidance.fix_memory_s, side="left"))
        states = self.fix_states[first:n_fix].copy()
        fix = None
        for t_s, state in zip(times[first:].tolist(), states, strict=True):
            fix = Fix(t_s, state)
            guidance.remember(fix)
        return fix

    def _hand_supply(self, guidance: Guidance, n: int) -> None:
        """``guidance.use_supply`` with each step's fitted values, as the engine's passes call it
        (a value repeated is handed once: the call is idempotent)."""
        if n == 0:
            return
        fitted = self.fitted[:n]
        changed = np.flatnonzero(np.any(fitted[1:] != fitted[:-1], axis=1)) + 1
        for row in [0, *changed.tolist()]:
            guidance.use_supply(*fitted[row].tolist())


StepsFactory = Callable[..., "PythonSteps | CompiledSteps"]
"""What the engine is given: (plant, lockstep, sensor, controller, libration, result) to a stepper."""


def python_steps(plant: TetherPlant, lockstep: LockstepPlant | None, sensor: NavigationSensor | None,
                 controller: CurrentController, libration, result: FlightResult) -> PythonSteps:
    """Every step in the engine's Python pass."""
    return PythonSteps()


def compiled_covers(plant: TetherPlant, lockstep: LockstepPlant | None, sensor: NavigationSensor | None,
                    libration) -> bool:
    """The compiled stretch flies this configuration (the module's docstring says which)."""
    if lockstep is None or (libration is None) != (plant.attitude is None):
        return False
    if sensor is None:
        return True
    config = sensor.config
    return config.propagation == "hold" or config.dropout_probability == 0.0


def compiled_or_python(plant: TetherPlant, lockstep: LockstepPlant | None, sensor: NavigationSensor | None,
                       controller: CurrentController, libration, result: FlightResult,
                       commands: list | None = None) -> PythonSteps | CompiledSteps:
    """:class:`CompiledSteps` where :func:`compiled_covers` says so, else :class:`PythonSteps`
    (``commands``: as :class:`CompiledSteps`)."""
    if compiled_covers(plant, lockstep, sensor, libration):
        return CompiledSteps(plant, lockstep, sensor, controller, result, commands, libration)
    return PythonSteps()


def recording(commands: list) -> StepsFactory:
    """:func:`compiled_or_python` whose compiled stretches add every command they fly to
    ``commands`` [A] (the engine's Python passes fly theirs through ``LockstepPlant.command``)."""
    def steps(*objects) -> PythonSteps | CompiledSteps:
        return compiled_or_python(*objects, commands=commands)
    return steps
