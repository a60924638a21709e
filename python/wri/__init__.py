"""wri: frequency-domain nonlinear response of wire rope isolators, from Python.

Systems come from the model files of the command line (``load``) or from dictionaries with the
same keys (``system``); ``describe`` gives k'(Z), k''(Z) and eta(Z) of one isolator; ``sweep`` runs
the sweeps of ``wri sweep`` (same rows, same numbers, same per-level summary); ``Solver`` solves one
frequency at a time for optimisation loops; ``calibrate`` fits a model to measured tables and sine
tests, or with ``system=`` to system frequency responses, as ``wri calibrate`` does; ``modes`` and
``mac`` are the linear modes of ``wri modes``; ``body``, ``sweep_body``, ``random_body`` and ``shock``
are a rigid body on many isolators as ``wri sweep``, ``wri random`` and ``wri shock`` run it, and
``structure``, ``structure_modes``, ``structure_response``, ``sweep_structure`` and ``shock`` a
flexible structure on isolators as ``wri modes``, ``wri sweep`` and ``wri shock`` run it. Bad input raises ValueError
with the message the command line prints; a point that did not converge is a status, never a
silent NaN. The solves release the GIL, so threads (concurrent.futures) run them in parallel. See
docs/python.md.
"""

import enum as _enum
import json as _json
import os as _os

import numpy as _np

from ._wri import (BodyRandomResult, BodySystem, CalibrationResult, CountOutcome, DesignEvaluation, DesignResult,
                   DesignSpec, DesignStatus, Effect, FitFailure, FrfCalibrationResult, LinearisationStatus, Modes,
                   MonteCarloStatus, PointStatus, Psd, Pulse, RandomResult, Rejected, RejectionKind, ShockResult,
                   SolutionStatus, Structure, StructureModes, StructureShockResult, System, TransientStatus, grid,
                   point_status_name, solution_status_name)
from . import _wri

__all__ = ["System", "load", "system", "describe", "sweep", "SweepResult", "RowStatus", "Solver",
           "SolutionStatus", "PointStatus", "grid", "KINDS", "SOLVERS", "design_spec", "evaluate_design", "optimise",
           "DesignSpec", "DesignEvaluation", "DesignResult", "DesignStatus", "CountOutcome", "psd", "random",
           "Psd", "RandomResult", "LinearisationStatus", "MonteCarloStatus", "calibrate", "CalibrationResult",
           "Effect", "Rejected", "RejectionKind", "FitFailure", "FrfCalibrationResult"]

KINDS = ("base_displacement", "base_acceleration", "force")
SOLVERS = ("iterative", "hbm", "ruzicka", "all")
STANDARD_GRAVITY = 9.80665  # m/s^2, for levels in g


def load(path):
    """A system file or a bare isolator file (JSON, the formats of the command line)."""
    return _wri._load(_os.fspath(path))


def system(spec, name="<dict>", base_dir="."):
    """A system (or a bare isolator) from a dict with the keys of a system file, or its JSON text.

    Messages name ``name`` where the command line names the file; ``base_dir`` resolves the file
    names of measured tables.
    """
    text = spec if isinstance(spec, str) else _json.dumps(spec, allow_nan=False)
    return _wri._from_text(text, name, _os.fspath(base_dir))


def _as_system(s):
    if isinstance(s, System):
        return s
    if isinstance(s, BodySystem) or (isinstance(s, dict) and ("body" in s or "mounts" in s)) or (
            isinstance(s, (str, _os.PathLike)) and _is_file(s)
            and _wri._system_file_kind(_os.fspath(s)) == "rigid_body"):
        raise ValueError("system: {} is a rigid body on mounts; use wri.sweep_body, wri.random_body or wri.shock "
                         "(docs/python.md)".format(s.source if isinstance(s, BodySystem) else
                                                   "<dict>" if isinstance(s, dict) else _os.fspath(s)))
    if isinstance(s, dict):
        return system(s)
    return load(s)


def _is_file(path):
    return _os.path.isfile(_os.fspath(path))


def describe(model, amplitudes, definition="first-harmonic", preload=None):
    """k'(Z), k''(Z) and eta(Z) of ONE isolator at the amplitudes Z [m], as ``wri describe``.

    ``model``: a System, a path or a dict. Returns a dict of NumPy arrays ``amplitude``,
    ``storage`` (k' [N/m]), ``loss`` (k'' [N/m]), ``loss_factor`` (eta) and the list ``range``
    ("inside", or "below-range"/"above-range" outside a measured table's data).
    """
    return _wri._describe(_as_system(model), _np.atleast_1d(_np.asarray(amplitudes, dtype=float)),
                          definition, preload)


class RowStatus(_enum.Enum):
    """What a sweep row is, from its converged, stable and branch columns (the status string says why)."""
    STABLE = "stable"              # converged solution, stable
    UNSTABLE = "unstable"          # converged solution, unstable (middle branch of a fold)
    NOT_CONVERGED = "not_converged"  # a solution was sought but not reached to tolerance
    NO_SOLUTION = "no_solution"    # no solution at this frequency (branch -1, empty cells in the CSV)


class SweepResult:
    """The rows of a sweep as NumPy arrays (one entry per CSV row) and the per-level reports.

    Arrays: frequency [Hz], level (SI), branch, z [m], transmissibility (|X/Y|, or |X/F| [m/N]),
    phase [deg], storage [N/m] (n k'), loss_factor, converged, stable, iterations,
    peak_accel_ratio (harmonic balance; NaN elsewhere), harmonics. Lists: solver, status (the CSV's
    status column), row_status (RowStatus). ``reports`` (dicts), ``summary`` (the text of
    ``wri sweep --summary``), ``warnings``, ``csv`` (the bytes ``wri sweep`` writes, when asked).
    Numbers of rows without a solution are NaN and their row_status says so.
    """

    _ARRAYS = ("frequency", "level", "branch", "z", "transmissibility", "phase", "storage", "loss_factor",
               "converged", "stable", "iterations", "peak_accel_ratio", "harmonics")

    def __init__(self, d):
        for k in self._ARRAYS:
            setattr(self, k, d[k])
        self.solver = d["solver"]
        self.status = d["status"]
        self.excitation = d["excitation"]
        self.reports = d["reports"]
        self.summary = d["summary"]
        self.warnings = d["warnings"]
        self.subtitle = d["subtitle"]
        self.converged_count = d["converged_count"]
        self.points = d["points"]
        self.csv = d.get("csv")
        self.row_status = [
            RowStatus.NO_SOLUTION if b < 0 else
            (RowStatus.STABLE if s else RowStatus.UNSTABLE) if c else RowStatus.NOT_CONVERGED
            for b, c, s in zip(self.branch.tolist(), self.converged.tolist(), self.stable.tolist())]

    def __len__(self):
        return len(self.frequency)

    def as_dict(self):
        """Every column as a dict of arrays and lists."""
        d = {k: getattr(self, k) for k in self._ARRAYS}
        d.update(solver=self.solver, status=self.status, row_status=self.row_status)
        return d

    def __repr__(self):
        return "wri.SweepResult({} rows, {} of {} points converged)".format(len(self), self.converged_count,
                                                                            self.points)


def sweep(system, levels, freq, kind="base_displacement", solver="iterative", harmonics=None, samples=None,
          odd_only=None, direction=None, threads=1, definition="auto", method="robust", start="previous",
          relaxation=1.0, step_tolerance=1e-10, max_iterations=500, residual_tolerance=1e-10, z_min=0.0,
          z_max=0.0, nodes_per_decade=50, csv=False, progress=None, progress_interval=0.1):
    """A frequency sweep as ``wri sweep`` runs it; returns a SweepResult.

    ``levels``: Y [m], A [m/s^2] (``kind='base_acceleration'``; 0.5 g is ``0.5 * wri.STANDARD_GRAVITY``)
    or F [N]. ``freq``: ascending frequencies [Hz] (``wri.grid(2, 120, 500, log=True)`` is the
    command line's ``--freq 2:120:500:log``). ``solver``: 'iterative', 'hbm', 'ruzicka' or 'all';
    ``harmonics``, ``samples``, ``odd_only`` and ``direction`` ('up', 'down', 'both') steer harmonic
    balance; the remaining settings are the iterative solver's (the options of ``wri sweep``).
    ``threads`` gives the same result as 1. ``csv=True`` also keeps the CSV text.
    ``progress(done, total)``, if given, is called with the GIL held at most every
    ``progress_interval`` seconds and once at the end with done == total; an exception it raises
    stops the sweep and propagates.
    """
    r = _wri._sweep(_as_system(system), _np.atleast_1d(_np.asarray(levels, dtype=float)),
                    _np.atleast_1d(_np.asarray(freq, dtype=float)), kind, solver, harmonics, samples, odd_only,
                    direction, int(threads), definition, method, start, float(relaxation), float(step_tolerance),
                    int(max_iterations), float(residual_tolerance), float(z_min), float(z_max),
                    int(nodes_per_decade), bool(csv), progress, float(progress_interval))
    return SweepResult(r)


class Solver:
    """The iterative solver of one system, built once (tabulates n k*(Z)), solved per frequency.

    ``solve(frequency, level, kind)`` returns a dict: ``status`` (PointStatus) and ``solutions``,
    a list (sorted by Z) of dicts with z, transmissibility, phase, storage, loss_factor, status
    (SolutionStatus), converged, stable, residual, iterations, range, slip.
    ``peak_transmissibility(freq, level, kind)`` returns (largest converged |T| per frequency, NaN
    where none, PointStatus codes as ints). Thread-safe: one Solver may serve many threads.
    """

    def __init__(self, system, definition="auto", z_min=0.0, z_max=0.0, nodes_per_decade=50,
                 residual_tolerance=1e-10, max_evaluations=200):
        self._s = _wri._Solver(_as_system(system), definition, float(z_min), float(z_max), int(nodes_per_decade),
                               float(residual_tolerance), int(max_evaluations))

    @property
    def z_min(self):
        return self._s.z_min

    @property
    def z_max(self):
        return self._s.z_max

    def solve(self, frequency, level, kind="base_displacement"):
        return self._s.solve(float(frequency), float(level), kind)

    def peak_transmissibility(self, freq, level, kind="base_displacement"):
        return self._s.peak_transmissibility(_np.atleast_1d(_np.asarray(freq, dtype=float)), float(level), kind)


def design_spec(spec, name="<dict>", base_dir="."):
    """The design problem of ``wri optimise``: a spec file's path, or a dict with its keys (or JSON text).

    Bad input raises ValueError with the message ``wri optimise`` prints (naming ``name`` where it
    names the file); ``base_dir`` resolves the catalogue isolator's file name.
    """
    if isinstance(spec, DesignSpec):
        return spec
    if isinstance(spec, dict):
        return _wri._design_spec_from_text(_json.dumps(spec, allow_nan=False), name, _os.fspath(base_dir))
    if isinstance(spec, str) and spec.lstrip().startswith("{"):
        return _wri._design_spec_from_text(spec, name, _os.fspath(base_dir))
    return _wri._design_spec_load(_os.fspath(spec))


def evaluate_design(spec, isolators, scale, preload_N=0.0):
    """One design as ``wri optimise`` evaluates it: n isolators of the catalogue scaled by ``scale``,
    static preload ``preload_N`` [N]. Returns a DesignEvaluation: sag_m, onset_hz (largest isolation
    onset over the levels; inf: none in the band), peak (largest peak |T|; inf: unbounded), peak_hz,
    feasible (sag, onset and a bounded peak), objective (peak, or 1e3 when unbounded). GIL released.
    """
    return _wri._evaluate_design(design_spec(spec), int(isolators), float(scale), float(preload_N))


def optimise(spec, progress=None, progress_interval=0.1):
    """Solves the design problem as ``wri optimise`` does (same evaluations, same optimum).

    Returns a DesignResult: ``status`` (DesignStatus.OPTIMUM or NO_FEASIBLE_DESIGN, never an
    exception), ``best`` (a DesignEvaluation, None without an optimum), ``counts`` (CountOutcome per
    isolator count), ``history`` (every evaluation), ``history_csv`` (the bytes of ``--history``),
    ``optimum_json(spec_file)`` (the bytes of ``--out``) and ``optimum_system()``.
    ``progress(done, total)``: evaluations so far and the budget (an upper bound), called with the
    GIL held at most every ``progress_interval`` seconds and once at the end with done == total; an
    exception it raises stops the run and propagates.
    """
    return _wri._optimise(design_spec(spec), progress, float(progress_interval))


def psd(spec, levels=None):
    """A base-acceleration PSD, as ``wri random --psd`` takes it.

    ``spec``: breakpoints "F:LEVEL,..." (Hz:g^2/Hz, log-log between them; a level may be a slope
    such as "-6dB" per octave), the name of a CSV file (frequency,level), a Psd, or with ``levels``
    the breakpoint frequencies [Hz] and levels [g^2/Hz] as arrays. Bad input raises ValueError.
    """
    return _as_psd(spec, levels)


def _as_psd(spec, levels=None):
    if isinstance(spec, Psd):
        return spec
    if levels is not None:
        return _wri._psd_points(_np.asarray(spec, dtype=float), _np.asarray(levels, dtype=float))
    return _wri._psd_text(_os.fspath(spec))


def random(system, psd, monte_carlo=0, seed=1, record=16.0, transient=None, progress=None,
           progress_interval=0.1):
    """Response of a system to a base-acceleration PSD, as ``wri random`` (same numbers, same
    summary.json and psd.csv).

    Equivalent linearisation (Caughey's average of the first-harmonic k(Z) over a Rayleigh
    amplitude, iterated to self-consistency); with ``monte_carlo`` = N >= 2 also the time-domain
    reference (N realisations of ``record`` seconds after ``transient`` seconds, by default four
    decay times of the linearised system). Returns a RandomResult: ``status`` (LinearisationStatus;
    no self-consistent response is a status, not an exception), ``solution`` and ``solutions``
    (dicts), the spectra as arrays, ``monte_carlo`` (a dict, or None), ``summary_json()``,
    ``psd_csv()`` and ``monte_carlo_csv()`` (the bytes ``wri random --out`` writes). ``progress(done,
    total)`` is called per Monte Carlo realisation (GIL held, rate-limited); an exception it raises
    stops the run and propagates. The GIL is released during the run.
    """
    return _wri._random(_as_system(system), _as_psd(psd), int(monte_carlo), int(seed), float(record),
                        None if transient is None else float(transient), progress, float(progress_interval))


_TABLE_KEYS = frozenset(("amplitude", "k_dyn", "loss_factor", "frequency", "preload", "definition", "name"))
_SINE_TEST_KEYS = frozenset(("time", "displacement", "force", "test", "name"))


def calibrate(data, max_effects=5, min_cycles=3, progress=None, system=None):
    """The material calibration of ``wri calibrate --data ...`` (docs/calibration.md); returns a
    CalibrationResult. With ``system``, the FRF calibration of ``wri calibrate --data ... --system S``
    (docs/frf_fit.md) on system frequency response files; returns an FrfCalibrationResult.

    ``data``: a data file's path (a characterisation table or a hysteresis time series, as the
    command line reads it) or a list of paths (``--data`` repeated); or, instead of files, one dict
    of NumPy arrays or a list of them:

    - a table: ``{"amplitude": [m], "k_dyn": [N/m], "loss_factor": [-]}``, optionally
      ``"frequency"`` [Hz] and ``"preload"`` [m] (arrays, or one number for every row) and
      ``"definition"`` ('secant' or 'first_harmonic', one string or one per row; default secant);
    - one sine test: ``{"time": [s], "displacement": [m], "force": [N]}``, optionally ``"test"``
      (its id); a NaN displacement or force is a gap in the record, as an empty cell in a file.

    Each dict may carry ``"name"``, which messages name where the command line names the file
    (default ``<data[i]>``); a row is named by its 1-based index where a file's line is. Bad
    input raises ValueError with the command line's message. The GIL is released throughout.
    ``progress(text)``, if given, gets each line ``wri calibrate`` prints after ``calibrate: `` as
    the calibration goes (with the GIL held, on the calling thread); an exception it raises stops
    the calibration and propagates.

    ``system`` (a path, dict or System with ``mass_kg`` and ``isolators``; its isolator is a
    placeholder) makes ``data`` frequency response files (``frequency_hz,level,transmissibility``
    or ``frequency_hz,force_N,accelerance`` per level), or one dict of arrays:
    ``{"kind": "transmissibility" | "accelerance", "level": [Y in m, or A in m/s^2 with
    "base_acceleration": True, or F in N], "frequency": [Hz] (one array for every level, or one per
    level), "response": complex T or A/F per level (2-D levels x points, or a list of arrays), or
    "magnitude": |T| or |A/F| per level with optional "phase_deg"}`` (optionally ``"name"``, which
    messages name as ``NAME[level i]:ROW``). Arrays and files go through the same checks and the same
    calibration: equal data give equal results. ``max_effects`` and ``min_cycles`` do not
    apply to them. ``progress(text)`` then gets each line ``wri calibrate --system`` prints after
    ``wri calibrate: ``.
    """
    items = data if isinstance(data, (list, tuple)) else [data]
    if not items:
        raise ValueError("data: give at least one data file, table or sine test")
    if system is not None:
        return _calibrate_frf(items, system, max_effects, min_cycles, progress)
    dicts = [isinstance(x, dict) for x in items]
    if all(dicts):
        names = [str(x.get("name", "<data[{}]>".format(i))) for i, x in enumerate(items)]
        for name, x in zip(names, items):
            keys = _SINE_TEST_KEYS if "time" in x else _TABLE_KEYS
            unknown = sorted(set(x) - keys)
            if unknown:
                raise ValueError("{}: unknown key{} {} (a {} has {})".format(
                    name, "s" if len(unknown) > 1 else "", ", ".join(map(repr, unknown)),
                    "sine test" if "time" in x else "table", ", ".join(sorted(keys))))
        return _wri._calibrate_arrays(list(items), names, int(max_effects), int(min_cycles), progress)
    if any(dicts):
        raise ValueError("data: give either data files or dicts of arrays, not both")
    for x in items:
        if not isinstance(x, (str, bytes, _os.PathLike)):
            raise TypeError("data: expected a file's path, a dict of arrays or a list of them, got {}".format(
                type(x).__name__))
    return _wri._calibrate_files([_os.fspath(x) for x in items], int(max_effects), int(min_cycles), progress)


def _calibrate_frf(items, system, max_effects, min_cycles, progress):
    for key, value, default in (("max_effects", max_effects, 5), ("min_cycles", min_cycles, 3)):
        if value != default:
            raise ValueError("{}: applies to material data (tables, sine tests), not to frequency responses "
                             "(system=...)".format(key))
    if len(items) == 1 and isinstance(items[0], dict):
        declared = _as_system(system)
        _wri._check_solver_system(declared)
        return _calibrate_frf_arrays(items[0], declared, progress)
    for x in items:
        if not isinstance(x, (str, bytes, _os.PathLike)):
            raise TypeError("data: with system=..., expected frequency response files' paths or one dict of arrays, "
                            "got {}".format(type(x).__name__))
    declared = _as_system(system)
    _wri._check_solver_system(declared)
    return _wri._calibrate_frf_files([_os.fspath(x) for x in items], declared, progress)


_FRF_KEYS = frozenset(("kind", "level", "frequency", "response", "magnitude", "phase_deg", "base_acceleration",
                       "name"))


def _per_level(name, key, value, count):
    """One 1-D array per level from a 2-D array (levels x points), a list of arrays, or (frequency only)
    one 1-D array shared by every level."""
    if isinstance(value, (list, tuple)) and len(value) == count and all(_np.ndim(v) == 1 for v in value):
        return [_np.asarray(v) for v in value]
    a = _np.asarray(value)
    if a.ndim == 1 and key == "frequency":
        return [a] * count
    if a.ndim == 2 and a.shape[0] == count:
        return list(a)
    raise ValueError("{}: '{}' must be {} per level ({} levels): a 2-D array (levels x points) or a list of 1-D "
                     "arrays{}".format(name, key, "one 1-D array", count, ", or one 1-D array for every level"
                                       if key == "frequency" else ""))


def _calibrate_frf_arrays(d, declared, progress):
    """The FRF calibration on in-memory arrays (calibrate's docstring)."""
    name = str(d.get("name", "<data>"))
    unknown = sorted(set(d) - _FRF_KEYS)
    if unknown:
        raise ValueError("{}: unknown key{} {} (a frequency response has {})".format(
            name, "s" if len(unknown) > 1 else "", ", ".join(map(repr, unknown)), ", ".join(sorted(_FRF_KEYS))))
    for key in ("kind", "level", "frequency"):
        if key not in d:
            raise ValueError("{}: missing '{}'".format(name, key))
    if ("response" in d) == ("magnitude" in d):
        raise ValueError("{}: give either 'response' (complex) or 'magnitude' (with optional 'phase_deg')".format(name))
    if "phase_deg" in d and "magnitude" not in d:
        raise ValueError("{}: 'phase_deg' goes with 'magnitude'".format(name))
    levels = _np.atleast_1d(_np.asarray(d["level"], dtype=float))
    if levels.ndim != 1:
        raise ValueError("{}: 'level' must be one value per level".format(name))
    count = len(levels)
    frequency = [_np.asarray(f, dtype=float) for f in _per_level(name, "frequency", d["frequency"], count)]
    if "response" in d:
        magnitude = [_np.abs(_np.asarray(r)).astype(float) for r in _per_level(name, "response", d["response"], count)]
    else:
        magnitude = [_np.asarray(m, dtype=float) for m in _per_level(name, "magnitude", d["magnitude"], count)]
        if "phase_deg" in d:
            for i, p in enumerate(_per_level(name, "phase_deg", d["phase_deg"], count)):
                p = _np.asarray(p, dtype=float)
                if p.shape != magnitude[i].shape:
                    raise ValueError("{}[level {}]: 'phase_deg' has {} values for {} magnitudes".format(
                        name, i, p.size, magnitude[i].size))
                bad = _np.flatnonzero(~_np.isfinite(p))
                if bad.size:
                    raise ValueError("{}[level {}]:{}: phase_deg must be finite, got {}".format(
                        name, i, bad[0] + 1, p[bad[0]]))
    for i in range(count):
        if frequency[i].shape != magnitude[i].shape:
            raise ValueError("{}[level {}]: {} frequencies for {} response values".format(
                name, i, frequency[i].size, magnitude[i].size))
    return _wri._calibrate_frf_arrays(str(d["kind"]), levels.tolist(), [f.tolist() for f in frequency],
                                      [m.tolist() for m in magnitude], bool(d.get("base_acceleration", False)),
                                      name, declared, progress)


def _calibration_model(self):
    """The final model, as a dict (model.json)."""
    return _json.loads(self.model_json())


def _calibration_isolator(self, name="<calibrated>"):
    """The final model as a System (a bare isolator) for describe, or inside a system dict."""
    return system(self.model_json(), name=name)


CalibrationResult.model = property(_calibration_model)
CalibrationResult.baseline = property(lambda self: _json.loads(self.baseline_json()),
                                      doc="The baseline model, as a dict (baseline.json)")
CalibrationResult.summary = property(lambda self: _json.loads(self.summary_json()),
                                     doc="summary.json as a dict")
CalibrationResult.isolator = _calibration_isolator
FrfCalibrationResult.model = property(lambda self: _json.loads(self.model_json()),
                                      doc="The final model, as a dict (model.json: a system file)")
FrfCalibrationResult.baseline = property(lambda self: _json.loads(self.baseline_json()),
                                         doc="The baseline model, as a dict (baseline.json)")
FrfCalibrationResult.summary = property(lambda self: _json.loads(self.summary_json()),
                                        doc="summary.json as a dict")
FrfCalibrationResult.system = property(lambda self: system(self.model_json(), name="<calibrated>"),
                                       doc="The final model as a System (mass, isolators, fitted isolator)")


DOFS = ("x", "y", "z", "rx", "ry", "rz")  # the columns of Modes.shapes, mass_fraction, energy_share


def modes(system, state="stuck", name="<dict>", base_dir="."):
    """The linear modes of ``wri modes FILE --state STATE`` (docs/multibody.md §Modes); returns a Modes.

    ``system``: a system file's path (a rigid body on mounts, or a single-axis system, as the
    command line reads it), a dict with the keys of a rigid-body file (``"body"``, ``"mounts"``;
    ``name`` is what messages name, ``base_dir`` resolves ``{"file": ...}`` axis models), or a
    single-axis System or dict. ``state``: every isolator axis at its ``'stuck'`` (small-amplitude
    tangent) or ``'slipping'`` (large-amplitude limit) stiffness. Modes holds, one row per mode in
    ascending frequency, ``frequency`` [Hz], ``omega2``, ``shapes`` (n, 6: unit modal mass at the CG,
    columns DOFS), ``mass_fraction`` and ``energy_share`` (n, 6), ``dominant`` (a DOFS name per mode),
    ``axis_stiffness`` (the stiffness of every mount axis used, mount-major) and ``warnings`` (what
    the reader noticed but accepted). Bad input raises ValueError with the message of ``wri modes``.
    """
    if isinstance(system, System):
        return _wri._modes_system(system, state)
    if isinstance(system, BodySystem):
        return _wri._modes_body(system, state)
    if isinstance(system, dict):
        if "structure" in system:
            return structure_modes(system, state, name, base_dir)
        if "body" in system or "mounts" in system:
            return _wri._modes_body_text(_json.dumps(system, allow_nan=False), name, _os.fspath(base_dir), state)
        s = _wri._from_text(_json.dumps(system, allow_nan=False), name, _os.fspath(base_dir))
        _wri._check_solver_system(s)
        return _wri._modes_system(s, state)
    if _is_file(system) and _wri._system_file_kind(_os.fspath(system)) == "structure":
        return structure_modes(system, state)
    return _wri._modes_file(_os.fspath(system), state)


def mac(a, b):
    """The modal assurance criterion (thesis eq. 7.3) of two mode sets: MAC[i, j] = |a_i . b_j|^2 /
    ((a_i . a_i)(b_j . b_j)), rows for ``a``, columns for ``b``; each a Modes or an (n, 6) array of shapes
    (compare sets of one system: the shapes mix metres and radians)."""
    return _wri.mac(a, b)


__all__ += ["modes", "mac", "Modes", "DOFS"]


# --- a rigid body on many isolators (docs/multibody.md) ---

def body(spec, name="<dict>", base_dir="."):
    """A rigid body on mounts: a body system file's path, or a dict with its keys (``"body"``,
    ``"mounts"``, optionally ``"points"``, ``"viscous_Ns_per_m"``; docs/multibody.md §File format) or
    its JSON text. ``name`` is what messages name where the command line names the file; ``base_dir``
    resolves ``{"file": ...}`` axis models. Returns a BodySystem (``mounts``, ``points``, ``outputs``:
    the default output labels, ``warnings``: what the reader noticed but accepted). Bad input raises
    ValueError with the message of ``wri sweep BODY.json``.
    """
    if isinstance(spec, BodySystem):
        return spec
    if isinstance(spec, dict):
        return _wri._body_from_text(_json.dumps(spec, allow_nan=False), name, _os.fspath(base_dir))
    if isinstance(spec, str) and spec.lstrip().startswith("{"):
        return _wri._body_from_text(spec, name, _os.fspath(base_dir))
    return _wri._body_load(_os.fspath(spec))


def _direction(d):
    v = _np.asarray(d, dtype=float).ravel()
    return [float(x) for x in v]


def _labels(outputs):
    if outputs is None:
        return None
    if isinstance(outputs, str):
        return [outputs]
    return [str(x) for x in outputs]


class BodySweepResult(SweepResult):
    """The rows of a rigid body's sweep (``wri sweep BODY.json``): one entry per CSV row, as
    SweepResult, with ``output`` (the row's output label: cg.z, point:NAME.x, mount:A1.tc) and
    ``peak_accel_m_per_s2`` (base acceleration runs: the output's peak acceleration; NaN for a
    rotation, a mount axis, or another excitation). ``z`` is the output's amplitude, ``transmissibility``
    its ratio to the base amplitude (or to the force), ``storage`` and ``loss_factor`` empty (NaN).
    ``of(label)`` selects one output's rows (a boolean mask).
    """

    _ARRAYS = SweepResult._ARRAYS + ("peak_accel_m_per_s2",)

    def __init__(self, d):
        SweepResult.__init__(self, d)
        self.peak_accel_m_per_s2 = d["peak_accel_m_per_s2"]
        self.output = d["output"]

    def of(self, label):
        """Boolean mask of the rows of output ``label``."""
        return _np.array([o == label for o in self.output], dtype=bool)

    def as_dict(self):
        d = SweepResult.as_dict(self)
        d["output"] = self.output
        return d

    def __repr__(self):
        return "wri.BodySweepResult({} rows, {} of {} points converged)".format(len(self), self.converged_count,
                                                                                self.points)


def sweep_body(system, levels, freq, kind="base_displacement", solver="iterative", outputs=None,
               base_direction=(0.0, 0.0, 1.0), definition="auto", harmonics=None, samples=None, direction=None,
               residual_tolerance=None, max_iterations=None, csv=False, progress=None, progress_interval=0.1):
    """The sweep of a rigid body on many isolators, as ``wri sweep BODY.json`` runs it; returns a
    BodySweepResult (the same rows, numbers and summary; ``csv=True`` keeps the CSV's bytes).

    ``system``: a body file's path, a dict with its keys, or a BodySystem (``wri.body``).
    ``levels``, ``freq``, ``kind``: as ``sweep`` (the base moves along ``base_direction``, or the force
    acts at the CG along it; any length, not zero). ``solver``: 'iterative' (Newton on every mount
    axis's amplitude, continued both ways), 'hbm' (harmonic balance with arclength continuation;
    ``harmonics``, ``samples``, ``direction`` = 'up', 'down' or 'both') or 'ruzicka' (where the body
    reduces exactly to one axis). ``outputs``: labels (``cg.x`` .. ``cg.rz``, ``point:NAME.x``,
    ``mount:NAME.tc``); default the CG's six motions, every point and every mount axis.
    ``residual_tolerance`` and ``max_iterations``: the body Newton method's (``--residual-tolerance``,
    ``--max-iterations``); None: its defaults. ``progress(done, total)`` as in ``sweep``.
    """
    b = body(system)
    r = _wri._sweep_body(b, _np.atleast_1d(_np.asarray(levels, dtype=float)),
                         _np.atleast_1d(_np.asarray(freq, dtype=float)), kind, solver, _labels(outputs),
                         _direction(base_direction), definition, harmonics, samples, direction,
                         None if residual_tolerance is None else float(residual_tolerance),
                         None if max_iterations is None else int(max_iterations), bool(csv), progress,
                         float(progress_interval))
    return BodySweepResult(r)


class BodySolver:
    """The iterative solver of a rigid body, built once (every mount axis's amplitude model), solved
    per frequency: the single-frequency counterpart of ``sweep_body(solver='iterative')`` for
    optimisation loops. ``definition``, ``residual_tolerance`` and ``max_iterations`` as in
    ``sweep_body``.

    ``solve(frequency, level, kind='base_displacement', base_direction=(0, 0, 1), outputs=None)``
    returns a dict: ``multiple`` (more than one steady state found) and ``solutions`` (sorted by the
    largest axis amplitude), each a dict with ``status`` (SolutionStatus), ``converged``, ``stable``,
    ``residual`` (the Newton residual) and ``equation_residual`` (the defining equation checked
    afresh), ``iterations``, ``relative`` and ``absolute`` (the CG's complex motion, 6 entries, DOFS
    order), ``axis_amplitude_m``, ``axis_storage_N_per_m``, ``axis_loss_N_per_m`` (every mount axis,
    mount-major) and ``outputs`` (label -> complex amplitude: absolute motion of cg and point outputs,
    a mount axis's deflection). It tries several starts (stuck, slipping, between) instead of
    continuing from a neighbour. Thread-safe: one BodySolver may serve many threads.
    """

    def __init__(self, system, definition="auto", residual_tolerance=None, max_iterations=None):
        self.body = body(system)
        self._s = _wri._BodySolver(self.body, definition,
                                   None if residual_tolerance is None else float(residual_tolerance),
                                   None if max_iterations is None else int(max_iterations))

    def solve(self, frequency, level, kind="base_displacement", base_direction=(0.0, 0.0, 1.0), outputs=None):
        return self._s.solve(float(frequency), float(level), kind, _direction(base_direction), _labels(outputs))


def random_body(system, psd, base_direction=(0.0, 0.0, 1.0), outputs=None, progress=None, progress_interval=0.1):
    """The response of a rigid body to a random base acceleration, as ``wri random BODY.json``
    (docs/random.md §Rigid body): every mount axis linearised at the RMS of its own deflection,
    iterated to self-consistency from the stuck and the slipping state.

    ``psd``: as ``random`` (``wri.psd``); ``base_direction``: the base's direction (any length, not
    zero); ``outputs``: labels as ``sweep_body`` (default: every CG motion, point and mount axis).
    Returns a BodyRandomResult: ``status`` (LinearisationStatus; no self-consistent state is a
    status, not an exception), ``solution`` (None without one; a dict: ``response_grms``, ``axes``
    with every mount axis's RMS, 3-sigma deflection and k_eq, ``outputs`` with RMS values,
    ``modes_hz``), ``solutions``, the spectra (``frequency_hz``, ``input_g2_per_Hz``, ``output_psd``
    and ``output_psd_units`` by label), ``summary_json()`` and ``psd_csv()`` (the bytes ``wri random``
    writes). ``progress(iteration, max_iterations)`` is called per iteration (GIL held, rate-limited);
    an exception it raises stops the run and propagates. The GIL is released during the solve.
    """
    return _wri._random_body(body(system), _as_psd(psd), _direction(base_direction), _labels(outputs), progress,
                             float(progress_interval))


# --- shock (docs/shock.md) ---

def pulse(spec=None, peak_m_per_s2=None, duration_s=None, time_s=None, accel_m_per_s2=None):
    """A base acceleration pulse, as ``wri shock --pulse`` takes it.

    ``pulse("half-sine:50g:11ms")`` (SHAPE:PEAK:DURATION: half-sine, haversine or sawtooth; PEAK in g
    or m/s^2, DURATION in s or ms), ``pulse("record.csv")`` (a measured record: columns time and
    accel, docs/shock.md), ``pulse("haversine", peak_m_per_s2=490.3, duration_s=0.011)``, or a
    measured record from arrays ``pulse(time_s=t, accel_m_per_s2=a)``. Bad input raises ValueError.
    """
    if isinstance(spec, Pulse):
        return spec
    if time_s is not None or accel_m_per_s2 is not None:
        if spec is not None or time_s is None or accel_m_per_s2 is None:
            raise ValueError("pulse: a measured record needs time_s and accel_m_per_s2, and no spec")
        return _wri._pulse_measured(_np.asarray(time_s, dtype=float), _np.asarray(accel_m_per_s2, dtype=float))
    if peak_m_per_s2 is not None or duration_s is not None:
        if spec is None or peak_m_per_s2 is None or duration_s is None:
            raise ValueError("pulse: a classical pulse needs its shape, peak_m_per_s2 and duration_s")
        return _wri._pulse_classical(str(spec), float(peak_m_per_s2), float(duration_s))
    if spec is None:
        raise ValueError("pulse: give SHAPE:PEAK:DURATION (e.g. half-sine:50g:11ms), a CSV file or arrays")
    return _wri._pulse_text(_os.fspath(spec))


def shock(system, pulse, base_direction=(0.0, 0.0, 1.0), outputs=None, duration=0.0, sample_interval=0.0,
          rtol=1e-9, srs_damping=0.05, srs_min=10.0, srs_max=2000.0, srs_per_octave=12, model="reduced"):
    """The transient of a rigid body (or a single-axis system) under a base acceleration pulse, as
    ``wri shock`` computes it (docs/shock.md): the same samples, peaks, deflections, energy balance
    and shock response spectra.

    ``system``: a body file's path, a dict or BodySystem (``wri.body``), or a single-axis system (a
    path, dict or System; it moves along z only). ``pulse``: a Pulse or what ``wri.pulse`` takes.
    ``base_direction``: the direction of the base acceleration (any length). ``outputs``: labels as
    ``sweep_body`` (cg and point outputs record absolute acceleration, mount outputs the axis's
    deflection). ``duration`` (0: pulse end + 0.25 s), ``sample_interval`` (0: 1 / (10 srs_max), at most
    the pulse duration / 200), ``rtol``, and the SRS's ``srs_damping``, ``srs_min``, ``srs_max``,
    ``srs_per_octave``: the options of ``wri shock``.

    A flexible structure (a Structure from ``wri.structure``, a structure system file or a dict with
    its ``"structure"`` key; docs/structure.md §Shock) moves on its Craig-Bampton reduction
    (``model='reduced'``) or on the dense full model (``model='full'``, the reduction's reference),
    as ``wri shock STRUCTURE.json --model``; its ``outputs`` are ``dof:NAME`` (the DOF's absolute
    acceleration) and ``mount:NAME.tc|shear|roll`` (default: every named DOF, then every mount axis),
    and it returns a StructureShockResult with the members of a ShockResult (``energy`` has
    ``elastic_J``, the structure's own elastic energy). ``model`` on a body or a single-axis system
    raises ValueError, as does a structure with a loss factor (no time-domain law).

    Returns a ShockResult: ``status`` (TransientStatus; an integration that stopped is a status with
    ``message``, and then ``srs`` and ``summary_json()`` are None), ``time_s``,
    ``base_accel_m_per_s2``, ``values`` (label -> array, unit in ``units``), ``peak`` (label -> largest
    |value|), ``largest_deflections`` (mount axis -> (max_m, min_m)), ``energy``, ``integrator``,
    ``srs_frequency_hz`` and ``srs`` ("input" and every translational output -> maximax [m/s^2]),
    ``summary`` (summary.json as a dict) and ``summary_json()`` (its text, naming ``source``). The GIL is
    released during the integration. ``time_csv()`` and ``srs_csv()`` give the bytes of time.csv and
    srs.csv (None when the integration stopped).
    """
    p = globals()["pulse"](pulse)
    if model not in ("reduced", "full"):
        raise ValueError("model {}: expected reduced or full".format(model))
    if (isinstance(system, Structure) or (isinstance(system, dict) and "structure" in system)
            or (isinstance(system, str) and system.lstrip().startswith("{") and '"structure"' in system)
            or (isinstance(system, (str, _os.PathLike)) and _is_file(system)
                and _wri._system_file_kind(_os.fspath(system)) == "structure")):
        return _wri._shock_structure(structure(system), p, _direction(base_direction), _labels(outputs),
                                     float(duration), float(sample_interval), float(rtol), float(srs_damping),
                                     float(srs_min), float(srs_max), int(srs_per_octave), model)
    if model != "reduced":
        source = system.source if isinstance(system, (System, BodySystem)) else (
            "<dict>" if isinstance(system, dict) else _os.fspath(system))
        raise ValueError("model {}: applies to a flexible structure only; {} is not one".format(model, source))
    if isinstance(system, (System, BodySystem)):
        s = system
    elif isinstance(system, dict):
        s = body(system) if ("body" in system or "mounts" in system) else globals()["system"](system)
    elif _is_file(system) and _wri._system_file_kind(_os.fspath(system)) == "rigid_body":
        s = body(system)
    else:
        s = load(system)
    if isinstance(s, System):
        _wri._check_solver_system(s)
    return _wri._shock(s, p, _direction(base_direction), _labels(outputs), float(duration), float(sample_interval),
                       float(rtol), float(srs_damping), float(srs_min), float(srs_max), int(srs_per_octave))


ShockResult.summary = property(lambda self: None if self.summary_json() is None else _json.loads(self.summary_json()),
                               doc="summary.json of wri shock as a dict (None when the integration stopped)")
StructureShockResult.summary = ShockResult.summary
BodyRandomResult.summary = property(
    lambda self: None if self.summary_json() is None else _json.loads(self.summary_json()),
    doc="summary.json of wri random as a dict (None without a solution)")


# --- a flexible structure on isolators (docs/structure.md) ---

def structure(spec, name="<dict>", base_dir="."):
    """A flexible structure on isolators (docs/structure.md): a structure system file's path, or a
    dict with its keys (``"structure"``, ``"mounts"``, ``"outputs"``; ``name`` is what messages name,
    ``base_dir`` resolves the matrix and axis model files) or its JSON text. Reads K and M, checks
    them and reduces them by Craig-Bampton at the attachment DOFs once (GIL released); returns a
    Structure (``dofs``, ``mounts``, ``outputs``, ``output_dofs``, ``attachment_dofs``, ``axis_count``,
    ``axis_stiffness(state)``, ``structural_loss_N_per_m``, ``warnings``) for ``structure_modes`` and
    ``structure_response``. Bad input raises ValueError with the message of ``wri modes``.
    """
    if isinstance(spec, Structure):
        return spec
    if isinstance(spec, dict):
        return _wri._structure_from_text(_json.dumps(spec, allow_nan=False), name, _os.fspath(base_dir))
    if isinstance(spec, str) and spec.lstrip().startswith("{"):
        return _wri._structure_from_text(spec, name, _os.fspath(base_dir))
    return _wri._structure_load(_os.fspath(spec))


def structure_modes(system, state="stuck", name="<dict>", base_dir="."):
    """The modes of ``wri modes STRUCTURE.json --state STATE`` (docs/structure.md): the structure of a
    finite-element model (Matrix Market K and M) reduced by Craig-Bampton at the attachment DOFs, on
    its isolators at every axis's ``'stuck'`` or ``'slipping'`` stiffness.

    ``system``: a Structure (``wri.structure``), a structure system file's path or a dict with its
    keys. Returns a StructureModes: ``frequency`` [Hz], ``omega2``, ``mass_fraction`` (n, 3: base
    translation along x, y, z), ``output_shapes`` (n, len(outputs): phi at each named output DOF, unit
    modal mass), ``outputs``, ``axis_stiffness``, ``reduction`` (a dict: dofs, reduced_size,
    boundary_dofs, fixed_interface_modes, fixed_interface_hz, residual_vectors, cutoff_hz) and
    ``warnings``. Bad input raises ValueError with the message of ``wri modes``; the GIL is released.
    """
    return _wri._structure_modes(structure(system, name, base_dir), state)


def structure_response(system, freq, state="stuck", axis_stiffness=None, base_input="displacement",
                       base_amplitude=1.0, base_direction=(0.0, 0.0, 1.0), loads=None, full=False):
    """The linear steady-state response of a structure on its isolators (docs/structure.md §Linear
    analysis) at the frequencies ``freq`` [Hz]: D(w) X = sum_e (k*_e + j w c_e) B_e^T (e . d) Y + F.

    ``axis_stiffness``: k*_e of every mount axis, mount-major (complex [N/m]; ``Structure.axis_count``
    values); None: each axis at its ``state`` stiffness with its structural loss as the imaginary
    part. The base moves by ``base_amplitude`` along ``base_direction`` (``base_input``
    'displacement': Y [m]; 'acceleration': A [m/s^2], Y = -A / w^2; 0: it does not move); ``loads``
    are harmonic forces at DOFs, a dict {dof: force} or (dof, force) pairs (0-based DOFs, as the
    system file numbers them). ``full=True`` solves the full sparse model instead of the
    Craig-Bampton coordinates (the reference of the reduction). Returns a dict: ``frequency``,
    ``outputs`` (the names), ``response`` (complex, (len(freq), len(outputs)): the absolute motion X of
    each output DOF), ``attachment_dofs`` and ``attachments`` (X at each). A singular D(w) (an undamped
    resonance) raises ValueError naming the frequency. The GIL is released.
    """
    s = structure(system)
    if axis_stiffness is None:
        k = s.axis_stiffness(state) + 1j * s.structural_loss_N_per_m
    else:
        k = _np.asarray(axis_stiffness, dtype=complex).ravel()
    if loads is None:
        pairs = []
    else:
        items = loads.items() if isinstance(loads, dict) else loads
        pairs = [(int(d), float(f)) for d, f in items]
    r = _wri._structure_response(s, _np.atleast_1d(_np.asarray(freq, dtype=float)), k, base_input,
                                 float(base_amplitude), _direction(base_direction), pairs, bool(full))
    return {"frequency": r["frequency"], "outputs": s.outputs, "response": r["outputs"],
            "attachment_dofs": s.attachment_dofs, "attachments": r["attachments"]}


def sweep_structure(system, levels, freq, kind="base_displacement", solver="iterative", outputs=None,
                    base_direction=(0.0, 0.0, 1.0), definition="auto", harmonics=None, samples=None, direction=None,
                    residual_tolerance=None, max_iterations=None, csv=False, progress=None, progress_interval=0.1):
    """The nonlinear sweep of a flexible structure on its isolators, as ``wri sweep STRUCTURE.json``
    runs it (docs/structure.md §Nonlinear response): the Craig-Bampton reduction (computed once by
    ``wri.structure``) swept by the iterative method or by harmonic balance. Returns a
    BodySweepResult with the same rows, numbers and summary (``csv=True`` keeps the CSV's bytes).

    ``system``: a Structure (``wri.structure``), a structure system file's path or a dict with its
    keys. ``levels``, ``freq``: as ``sweep``; ``kind``: 'base_displacement' or 'base_acceleration'
    (the base moves along ``base_direction``, any length; a force needs the DOF it acts at, which is
    refused). ``solver``: 'iterative' (Newton on every mount axis's amplitude, continued both ways;
    ``definition``, ``residual_tolerance``, ``max_iterations``) or 'hbm' (harmonic balance with
    arclength continuation; ``harmonics``, ``samples``, ``direction`` = 'up', 'down' or 'both').
    ``outputs``: labels ``dof:NAME`` (a named output DOF's absolute motion) and
    ``mount:NAME.tc|shear|roll`` (a mount axis's deflection); default every named DOF, then every
    mount axis. Settings of the other solver raise ValueError, as an unknown output does.
    ``progress(done, total)`` as in ``sweep``; the GIL is released during the sweep.
    """
    s = structure(system)
    r = _wri._sweep_structure(s, _np.atleast_1d(_np.asarray(levels, dtype=float)),
                              _np.atleast_1d(_np.asarray(freq, dtype=float)), kind, solver, _labels(outputs),
                              _direction(base_direction), definition, harmonics, samples, direction,
                              None if residual_tolerance is None else float(residual_tolerance),
                              None if max_iterations is None else int(max_iterations), bool(csv), progress,
                              float(progress_interval))
    return BodySweepResult(r)


__all__ += ["body", "BodySystem", "BodySolver", "sweep_body", "BodySweepResult", "random_body", "BodyRandomResult", "pulse", "Pulse",
            "shock", "ShockResult", "TransientStatus", "structure", "Structure", "structure_modes", "StructureModes",
            "structure_response", "sweep_structure", "StructureShockResult"]
