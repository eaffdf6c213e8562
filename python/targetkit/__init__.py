"""Targetkit from Python: scenarios as `targetkit run` solves them, and the building blocks.

    import targetkit
    problem = targetkit.load("scenarios/geo-transfer.yaml", overrides={"vehicle.thrust_N": 400})
    result = problem.solve()
    result.status, result.total_dv_mps, result.trajectory["t_s"]

A scenario is read, validated and solved by the same code as the command line (the io layer's
load_scenario and solve_scenario), so a result holds the numbers of result.json to the last
digit. Units and frames are those of docs/scenarios.md and docs/results.md. See docs/python.md.
"""

import json as _json
import math as _math
import os as _os

import numpy as _np

from . import _core
from ._core import (  # noqa: F401  (the building blocks, documented in their docstrings)
    Error,
    GuidanceSolution,
    InputError,
    NumericalError,
    correct_periodic_orbit,
    cr3bp_system,
    descent_guidance,
    dro_orbit,
    halo_orbit,
    kepler_propagate,
    kepler_propagate_with_stm,
    lambert,
    lyapunov_orbit,
    propagate,
    topocentric_state,
)

__version__ = _core.__version__

__all__ = [
    "load",
    "Problem",
    "Result",
    "Error",
    "InputError",
    "NumericalError",
    "NotSolvedError",
    "GuidanceSolution",
    "correct_periodic_orbit",
    "cr3bp_system",
    "descent_guidance",
    "dro_orbit",
    "halo_orbit",
    "kepler_propagate",
    "kepler_propagate_with_stm",
    "lambert",
    "lyapunov_orbit",
    "multiburn",
    "propagate",
    "topocentric_state",
]


class NotSolvedError(Error):
    """Raised by Result.raise_for_status() (and Problem.solve(check=True)) when the status is
    not 'converged': not converged, infeasible, or a reported constraint not met (the command
    line's exit code 1). The result is in .result."""

    def __init__(self, result):
        super().__init__(f"{result.name} ({result.problem}): {result.status}: {result.message}")
        self.result = result


def _override_value(value):
    """The text of one --set value: YAML for booleans and lists, repr for numbers."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        if isinstance(value, float) and not _math.isfinite(value):
            raise InputError(f"override value {value!r}: expected a finite number")
        return repr(value)
    if isinstance(value, (list, tuple, dict)):
        return _json.dumps(value)
    return str(value)


def _override_args(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{k}={_override_value(v)}" for k, v in overrides.items()]
    # a list of "dotted.key=value" strings, as given to --set
    return [str(o) for o in overrides]


class Problem:
    """A scenario loaded and validated (what `targetkit check` accepts)."""

    def __init__(self, source, overrides=None, name=None):
        self._overrides = _override_args(overrides)
        if isinstance(source, dict):
            # JSON is YAML: one key per line, so that messages name a line of this text.
            self._text = _json.dumps(source, indent=2, allow_nan=False)
            self._path = None
            self._display = name or "<dict>"
        else:
            self._text = None
            self._path = _os.fspath(source)
            self._display = self._path
        self._loaded = self._load()
        self.name = self._loaded.name
        self.kind = self._loaded.kind
        self.warnings = list(self._loaded.warnings)

    def _load(self):
        if self._path is not None:
            return _core.load_file(self._path, self._overrides)
        return _core.load_text(self._text, self._display, self._overrides)

    @property
    def overrides(self):
        """The --set arguments ('dotted.key=value') this problem was loaded with."""
        return list(self._overrides)

    def check(self):
        """Validates the scenario again (as `targetkit check`); returns its warnings.
        Raises InputError with the command line's message."""
        return list(self._load().warnings)

    def with_overrides(self, overrides):
        """The same scenario with further overrides (applied after this problem's own)."""
        p = Problem.__new__(Problem)
        p._overrides = self._overrides + _override_args(overrides)
        p._text, p._path, p._display = self._text, self._path, self._display
        p._loaded = p._load()
        p.name, p.kind, p.warnings = p._loaded.name, p._loaded.kind, list(p._loaded.warnings)
        return p

    def solve(self, check=False):
        """Solves the problem (the GIL is released meanwhile) and returns a Result.

        Not converging, an infeasible problem or an unmet reported constraint is not an
        exception: result.status says so (result.converged is False). With check=True those
        raise NotSolvedError instead. NumericalError (the command line's exit code 1) and
        InputError (exit code 2) are raised."""
        loaded = self._loaded if self._loaded is not None else self._load()
        self._loaded = None  # a loaded scenario solves once; the next solve loads it again
        text, columns, rows, warnings = loaded.solve()
        result = Result(_json.loads(text), columns, rows, warnings)
        if check:
            result.raise_for_status()
        return result

    def __repr__(self):
        return f"<targetkit.Problem {self.name!r} ({self.kind}) from {self._display}>"


class Result:
    """A solved scenario. Fields mirror result.json (docs/results.md):

    status, message, iterations, total_dv_mps, wall_time_s, problem, name: as in result.json;
    maneuvers, constraints: lists of dicts; history: the iteration history as a dict of numpy
    arrays (one per field: iteration, constraint_norm, step_norm, ... ; notes as a list);
    block: the problem kind's own block (result.json[problem]); json: the whole document;
    trajectory: dict column -> numpy array (trajectory.csv's columns, full precision; NaN where
    the file has an empty field), trajectory_columns and trajectory_table (2-D array) the same
    as a table; warnings: non-finite values written as null."""

    def __init__(self, doc, columns, rows, warnings):
        self.json = doc
        self.problem = doc["problem"]
        self.name = doc["scenario"]["name"]
        self.status = doc["status"]
        self.message = doc["message"]
        self.iterations = doc["iterations"]
        self.wall_time_s = doc["wall_time_s"]
        self.total_dv_mps = doc["total_dv_mps"]
        self.maneuvers = doc["maneuvers"]
        self.constraints = doc["constraints"]
        self.block = doc.get(self.problem, {})
        self.warnings = list(warnings)
        self.history_records = doc["history"]
        self.history = _columns_of(doc["history"])
        self.trajectory_columns = list(columns)
        self.trajectory_table = rows
        self.trajectory = {c: rows[:, i] for i, c in enumerate(columns)}

    @property
    def converged(self):
        """True when the status is 'converged' (the command line's exit code 0)."""
        return self.status == "converged"

    def raise_for_status(self):
        """Raises NotSolvedError unless converged; returns the result otherwise."""
        if not self.converged:
            raise NotSolvedError(self)
        return self

    def __getitem__(self, key):
        return self.json[key]

    def __repr__(self):
        return (f"<targetkit.Result {self.name!r} ({self.problem}): {self.status}, "
                f"total dv {self.total_dv_mps:.4f} m/s>")


def _columns_of(records):
    """A list of dicts as a dict of columns: numpy arrays for numbers, lists otherwise."""
    keys = []
    for r in records:
        for k in r:
            if k not in keys:
                keys.append(k)
    out = {}
    for k in keys:
        values = [r.get(k) for r in records]
        if all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))
               for v in values):
            out[k] = _np.array([_np.nan if v is None else v for v in values], dtype=float)
        else:
            out[k] = values
    return out


def load(source, overrides=None, name=None):
    """Loads and validates a scenario: `source` is a file path or a dict of the scenario's keys
    (as the YAML file would hold them); `overrides` a dict {"dotted.key": value} or a list of
    "dotted.key=value" strings, applied as `targetkit run --set` applies them.

    Returns a Problem. Raises InputError (a ValueError with .file, .line, .key) with the
    command line's message for bad input."""
    return Problem(source, overrides, name)


def multiburn(initial_state, final_state, thrust_N, isp_s, mass_kg, burns, *, gm=None,
              body_radius_m=None, g0=None, stages=None, final_time_estimate_s=None,
              nonnegative_arcs=(), initial_costate=None, initial_switch_times_s=(),
              thrust_continuation=None, options=None, name="multiburn",
              epoch="2000-01-01T12:00:00 TDB"):
    """OPBURN's chain (McAdoo, Jezewski & Dawkins, NASA TN D-7882; docs/methods-opburn.md): an
    optimal multiple-burn transfer by primer-vector theory, full thrust or coast, through the
    stages named (default: the costate estimate, the omega program, the inverse-square program),
    then, with thrust_continuation, thrust steps down (or up) to thrust_N. The GIL is released.

    Inverse-square gravity of gm [m^3/s^2] about a body of radius body_radius_m [m] (altitudes
    only); inertial axes of the states' right ascension and declination.
    initial_state, final_state: 6 numbers [x, y, z, vx, vy, vz] [m, m/s], or a dict of the
        paper's quantities: radius_m, speed_mps (required), right_ascension_deg,
        declination_deg, flight_path_angle_deg (above the local horizontal), azimuth_deg (of
        the velocity from north; 90 = east).
    thrust_N [N], isp_s [s], mass_kg [kg] at t0; g0 [m/s^2] for c = isp g0.
    burns: one dict per burn in time order: ignition_estimate_s, cutoff_estimate_s [s from t0],
        direction ('posigrade', 'retrograde', 'orbit_normal', 'anti_normal' or 'vector'),
        vector (inertial direction, with 'vector').
    stages: names from 'costate_estimate', 'omega', 'inverse_square', run in order.
    final_time_estimate_s [s]; nonnegative_arcs: arc indices kept >= 0 by the penalty of eq A1
        (0 = initial coast, 2n = final coast); initial_costate: lambda(t0) (6 numbers, the
        paper's units) instead of the estimate, with initial_switch_times_s t1..t2n+1 [s].
    thrust_continuation: dict start_thrust_N [N] (required), step_ratio, min_step_ratio,
        max_steps, stage ('inverse_square' or 'omega').
    options: dict of the iteration settings (max_iterations, tolerance, omega_segments,
        omega_fallback_segments, samples_per_arc, integration_tolerance, penalty_k, ...:
        optimal::MultiburnOptions' fields).
    Every default is the library's (optimal::MultiburnProblem, BurnEstimate, ThrustContinuation,
    MultiburnOptions), so the same values give the scenario kind multiburn_optimization's answer.

    Returns a Result like Problem.solve()'s: status, message, iterations, total_dv_mps, history
    (every stage's iterations, and each continuation solve's), maneuvers (start_epoch from
    epoch, an ISO-8601 time with its scale), constraints, trajectory (columns as trajectory.csv:
    t_s, position [m], velocity [m/s], mass [kg], primer...), and block: result.json's
    multiburn_optimization block (switch_times_s, costate, burns, intermediate_orbits, stages,
    primer_samples, negative_coasts, thrust_continuation). Not converging is a status, not an
    exception. Raises InputError for an invalid problem."""
    text, columns, rows, warnings = _core.multiburn(
        initial_state, final_state, thrust_N, isp_s, mass_kg, list(burns), gm=gm,
        body_radius_m=body_radius_m, g0=g0, stages=None if stages is None else list(stages),
        final_time_estimate_s=final_time_estimate_s, nonnegative_arcs=list(nonnegative_arcs),
        initial_costate=initial_costate, initial_switch_times_s=list(initial_switch_times_s),
        thrust_continuation=thrust_continuation, options=options, name=name, epoch=epoch)
    return Result(_json.loads(text), columns, rows, warnings)
