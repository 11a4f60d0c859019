"""stallflutter: nonlinear stall-flutter analysis of a wing with ONERA dynamic stall, from Python.

Thin over the C++ library and the command line's own code (the case reader, the JSON builders):
the same case files, the same checks and messages, the same numbers as ``stallflutter ... --json``.
Units are SI with angles in degrees where a name ends in ``_deg`` (docs/python.md).

    import stallflutter as sf
    case = sf.load_case("cases/stall-flutter-lco.toml", {"aero.stall.r10": 0.3})
    run = sf.simulate(case, 20.0)
    run.outcome, run.frequency_hz, run.history["alpha_deg"]

Invalid input raises ValueError with the command line's one-line message; a solver that runs but
produces no result raises SolverError. Every solve releases the GIL, so that Python threads run
several at once.
"""

from __future__ import annotations

import json as _json
import math as _math
from typing import Any, Dict, Iterable, Mapping, Optional, Tuple, Union

from . import _core

__all__ = ["Case", "LinearResult", "Result", "SimulationResult", "SolverError", "SweepResult", "linear", "load_case",
           "simulate", "sweep"]


class SolverError(RuntimeError):
    """A solver ran but produced no result: where the command line exits with code 3.

    Attributes:
        termination: how the solve ended, the result's termination (e.g. ``"failed"``, a
            simulation's outcome).
        message: the command line's one-line message (what it prints after ``error:``).
    """

    def __init__(self, termination: str, message: str) -> None:
        super().__init__(message)
        self.termination = termination
        self.message = message


_core._set_solver_error(SolverError)

Overrides = Union[Mapping[str, Any], Iterable[str], None]


def _toml_text(key: str, value: Any) -> str:
    """A Python value as the TOML text of ``--set key=TEXT``: bool as true/false, a number with
    all its digits (repr), a string as a TOML string (quoted: any text, spaces included), a list
    or tuple as a TOML array."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if _math.isnan(value):
            return "nan"
        if _math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _json.dumps(value)  # a JSON string is a TOML basic string (escapes included)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_text(key, v) for v in value) + "]"
    raise TypeError(f"override {key!r}: a {type(value).__name__} is not a TOML value (bool, int, float, str or a list)")


def _override_texts(overrides: Overrides) -> list:
    """``{"aero.stall.r10": 0.3}`` as ``["aero.stall.r10=0.3"]``; "key=value" texts as given."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        return [f"{key}={_toml_text(key, value)}" for key, value in overrides.items()]
    if isinstance(overrides, str):
        return [overrides]
    return [str(text) for text in overrides]


class Case:
    """A loaded, validated case file (docs/cases.md): what ``load_case`` returns.

    Immutable: ``with_`` returns a new Case, the same file read again with more overrides.
    """

    __slots__ = ("_loaded",)

    def __init__(self, loaded: "_core.Case") -> None:
        self._loaded = loaded

    @property
    def path(self) -> str:
        """The case file, as given to load_case."""
        return self._loaded.path

    @property
    def overrides(self) -> Tuple[str, ...]:
        """The ``--set`` overrides applied, in order, as "key=value" texts."""
        return tuple(self._loaded.overrides)

    @property
    def name(self) -> str:
        """model.name of the case ('' if it has none)."""
        return self._loaded.name

    @property
    def description(self) -> str:
        """The case's free text (not used by the analyses)."""
        return self._loaded.description

    @property
    def speed_m_s(self) -> Optional[float]:
        """flow.speed_m_s (m/s), simulate's default speed; None if the case has none."""
        return self._loaded.speed_m_s

    @property
    def strip_theory(self) -> bool:
        """Whether the case uses strip theory (aero.spanwise = "strip")."""
        return self._loaded.strip_theory

    def with_(self, overrides: Overrides = None, /, **more: Any) -> "Case":
        """A new Case: this one's file with its overrides, then ``overrides`` (a dict of dotted
        keys, or "key=value" texts) and ``more`` (e.g. ``case.with_(**{"aero.stall.r10": 0.3})``),
        validated as ``--set`` is. Raises ValueError with the command line's message."""
        return load_case(self.path, list(self.overrides) + _override_texts(overrides) + _override_texts(more))

    def __repr__(self) -> str:
        extra = "".join(f", {text!r}" for text in self.overrides)
        return f"stallflutter.Case({self.path!r}{extra})"


def load_case(path: str, overrides: Overrides = None) -> Case:
    """Reads the case file ``path`` (TOML, docs/cases.md), applies ``overrides`` in order as the
    command line's ``--set key=value`` and validates the result.

    Args:
        path: the case file.
        overrides: a dict of dotted keys and values (``{"aero.stall.r10": 0.3,
            "simulation.method": "bdf"}``; numbers keep all their digits, strings are TOML
            strings) or "key=value" texts, taken as --set takes them.

    Raises:
        ValueError: the case cannot be used as given; the message is the command line's, naming
            the file or the --set argument, the key, the value and what is allowed.
    """
    return Case(_core.load_case(str(path), _override_texts(overrides)))


class Result:
    """A command's result: its ``--json`` object's keys as attributes (nested objects as dicts,
    arrays as lists, null as None), from the command's own JSON builder. ``to_dict()`` is the
    whole object; ``keys()`` its keys in the command's order."""

    __slots__ = ("_fields",)

    def __init__(self, fields: Dict[str, Any]) -> None:
        object.__setattr__(self, "_fields", fields)

    def __getattr__(self, name: str) -> Any:
        try:
            return self._fields[name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no field {name!r}; its fields: "
                                 f"{', '.join(self._fields)}") from None

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __dir__(self) -> Iterable[str]:
        return list(super().__dir__()) + list(self._fields)

    def keys(self) -> Iterable[str]:
        """The JSON keys, in the command's order."""
        return self._fields.keys()

    def to_dict(self) -> Dict[str, Any]:
        """The result as the command's JSON object (a new dict)."""
        return _json.loads(_json.dumps(self._fields))

    def __repr__(self) -> str:
        shown = ", ".join(f"{k}={v!r}" for k, v in self._fields.items() if not isinstance(v, (dict, list)))
        return f"{type(self).__name__}({shown})"


class SimulationResult(Result):
    """What ``simulate`` returns: the fields of ``stallflutter simulate --json`` (docs/commands.md)
    as attributes, and ``history``.

    Attributes (the JSON keys; the cycle's fields are None unless outcome is "limit_cycle"):
        outcome: "decayed", "limit_cycle", "diverged" or "timed_out" ("failed" raises SolverError).
        termination: one sentence: why the run ended.
        speed_m_s: the airspeed (m/s).
        frequency_hz: the limit cycle's frequency (Hz).
        reduced_frequency: omega b / U of the cycle (1).
        period_s: the cycle's period (s).
        q1_mean, q1_amplitude, q1_half_range: bending coordinate q1 over the settled cycle: its
            mean, first-harmonic amplitude and half its peak-to-peak range (1, modal).
        q2_mean, q2_amplitude, q2_half_range: the same for the torsion coordinate q2 (rad, modal).
        alpha_mean_deg, alpha_amplitude_deg, alpha_half_range_deg: the angle of attack (deg).
        cl_mean, cl_amplitude, cl_half_range, cm_mean, cm_amplitude, cm_half_range: the lift and
            moment coefficients (1).
        cycles: Poincare crossings counted.
        steps, rhs_evaluations, rejected_steps, restarts: the integrator's work (counts).
        wall_time_s: the run's wall-clock time (s).
        end_time_s: where the run stopped (s).
        event_time_s: diverged: when the bound was crossed; limit cycle: when it settled (s).
        static_equilibrium: {found, alpha_deg (deg), q1, q2, stalled}: where the run started from.
        stability: the settled cycle's Floquet stability {ok, stable, largest_multiplier_modulus,
            largest_multiplier [re, im], trivial_multiplier_error}, or None.
        strip_modes, strip_stations, stations_xi, monitor_station_xi, modal_amplitudes,
            station_alpha_amplitudes_deg (deg): strip-theory cases only (docs/commands.md).

    history: one float64 numpy array per column of the history CSV (``simulate --out``):
        t_s (s), tau (U t / b, 1), q1, q2 (modal), q1_rate_per_s, q2_rate_per_s (1/s), h_m (m),
        theta_deg, alpha_deg (deg), cl, cm, cl2, cm2 (1). Empty arrays with ``history=False``.
        A strip-theory run has these columns (those of its monitor station), not yet the CSV's
        q3..qn and tip angles.
    """

    __slots__ = ("history",)

    def __init__(self, fields: Dict[str, Any], history: Dict[str, Any]) -> None:
        super().__init__(fields)
        object.__setattr__(self, "history", history)

    def history_frame(self) -> Any:
        """The history as a pandas DataFrame (needs pandas), one column per history array."""
        import pandas  # noqa: PLC0415 (optional dependency)

        return pandas.DataFrame(self.history)


class LinearResult(Result):
    """What ``linear`` returns: the fields of ``stallflutter linear --json`` as attributes.

    Attributes (None where the quantity does not exist):
        flutter_found: whether the eigenvalue search found a flutter point in the range.
        flutter_speed_m_s: the linear flutter speed from the state matrix's eigenvalues (m/s).
        flutter_speed_nondimensional: U / (b omega_alpha) there (1).
        flutter_frequency_hz: the flutter frequency (Hz).
        flutter_reduced_frequency: omega b / U there (1).
        flutter_message: why there is no flutter point (None when found).
        divergence_speed_m_s: the static divergence speed (m/s; None: no divergence).
        stall_onset_speed_m_s: where the static angle reaches stall (m/s).
        pk: the p-k method's point {found, flutter_speed_m_s (m/s), flutter_speed_nondimensional,
            flutter_frequency_hz (Hz), flutter_reduced_frequency, message}.
        strip_modes, strip_stations: strip-theory cases only (counts).
    """

    __slots__ = ()


def simulate(case: Case, speed_m_s: Optional[float] = None, *, duration_s: Optional[float] = None,
             no_early_stop: bool = False, allow_unstable_aero: bool = False, integrator: str = "cvode",
             history: bool = True) -> SimulationResult:
    """Time-domain simulation at one speed from the disturbed static equilibrium, until the
    motion decays, settles into a limit cycle, diverges or the time runs out: the ``simulate``
    command (docs/commands.md), with the Floquet stability of a settled cycle.

    Args:
        case: from load_case (two-mode or strip theory).
        speed_m_s: airspeed (m/s, > 0); default the case's flow.speed_m_s (``--speed``).
        duration_s: simulated time (s, > 0); default simulation.duration_s (``--duration``).
        no_early_stop: run the whole duration even once the motion has decayed or settled.
        allow_unstable_aero: run an ONERA set whose stall oscillator is not damped by itself.
        integrator: "cvode" (SUNDIALS CVODE, the reference), "dopri5" or "fehlberg78".
        history: record the time history (``SimulationResult.history``): the run of
            ``simulate --out``; False: the run without it (the integrator then does not stop at
            the output times, so its counts and last digits differ a little).

    Returns:
        SimulationResult: the JSON fields as attributes, ``history`` as numpy arrays.

    Raises:
        ValueError: a bad argument or a run the command refuses, with its message (naming the
            command line's flag: --speed, --duration, --integrator).
        SolverError: the run failed (the command's exit code 3).
    """
    text, columns = _core.simulate(case._loaded, None if speed_m_s is None else float(speed_m_s),
                                   None if duration_s is None else float(duration_s), bool(no_early_stop),
                                   bool(allow_unstable_aero), str(integrator), bool(history))
    return SimulationResult(_json.loads(text), columns)


def linear(case: Case, *, speed_range_m_s: Union[Tuple[float, float], str, None] = None) -> LinearResult:
    """Linear (unstalled) stability: the flutter speed from the eigenvalues and from the p-k
    method, the static divergence speed and the speed at which the static angle reaches stall:
    the ``linear`` command (docs/commands.md).

    Args:
        case: from load_case (two-mode or strip theory).
        speed_range_m_s: (A, B) in m/s, 0 < A < B, or its "A:B" text (``--speed-range``);
            default 0.02 (strip theory 0.1) to 40 b omega_alpha.

    Returns:
        LinearResult: the JSON fields as attributes.

    Raises:
        ValueError: a bad range, with the command line's message.
    """
    if speed_range_m_s is not None and not isinstance(speed_range_m_s, str):
        low, high = speed_range_m_s
        speed_range_m_s = f"{float(low)!r}:{float(high)!r}"
    return LinearResult(_json.loads(_core.linear(case._loaded, speed_range_m_s)))


class SweepResult(Result):
    """What ``sweep`` returns: the fields of ``stallflutter sweep --json`` as attributes, and
    ``columns``.

    Attributes:
        linear_flutter_speed_m_s: the linear flutter speed (m/s; None: none in the range).
        divergence_speed_m_s: the static divergence speed (m/s; None: no divergence).
        stall_onset_speed_m_s: per root angle ("8" for 8 deg), the stall-onset speed (m/s).
        rows: one dict per time-domain run and branch point, per root angle: root_angle_deg (deg),
            speed_m_s (m/s), method ("td" or "hb"), outcome, frequency_hz (Hz), alpha_mean_deg,
            alpha_amplitude_deg (deg), q2_amplitude, stable, beyond_divergence,
            mean_alpha_past_limit (None where they do not apply).
        hb_branches: per root angle, the HB-N branch's summary (harmonics, start_speed_m_s, start,
            points, onset_speed_m_s, fold speeds, ...), or None with method "td".

    columns: the rows as one numpy array per key: float64 for the numbers (NaN where None),
        a bool-or-None object array for the flags, str arrays for method and outcome.
    """

    __slots__ = ("columns",)

    def __init__(self, fields: Dict[str, Any]) -> None:
        super().__init__(fields)
        object.__setattr__(self, "columns", _columns(fields["rows"]))


def _columns(rows: list) -> Dict[str, Any]:
    """The rows as arrays, one per key (numbers float64 with NaN for None)."""
    import numpy  # noqa: PLC0415 (as the history's arrays)

    if not rows:
        return {}
    columns = {}
    for key in rows[0]:
        values = [row[key] for row in rows]
        if all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in values):
            columns[key] = numpy.array([numpy.nan if v is None else v for v in values], dtype=numpy.float64)
        elif all(isinstance(v, str) for v in values):
            columns[key] = numpy.array(values, dtype=str)
        else:
            columns[key] = numpy.array(values, dtype=object)
    return columns


def sweep(case: Case, speeds_m_s: Union[Tuple[float, float, int], str], *,
          root_angles_deg: Union[Iterable[float], str, None] = None, method: str = "td",
          integrator: str = "fehlberg78", threads: Optional[int] = None, continue_runs: bool = False,
          descending: bool = False, harmonics: int = 8, allow_unstable_aero: bool = False,
          max_speeds: int = 100000) -> SweepResult:
    """The wing over a range of airspeeds (and root angles): time-domain runs in parallel, each
    limit cycle with its Floquet stability, and/or the HB-N limit-cycle branch continued in
    airspeed: the ``sweep`` command (docs/commands.md), its keywords its options.

    Args:
        case: from load_case (two-mode or strip theory).
        speeds_m_s: (A, B, N): N speeds from A to B m/s (0 < A <= B), or the "A:B:N" text
            (``--speeds``).
        root_angles_deg: root angles (deg, each in (-90, 90)), or their "a,b" text
            (``--root-angles-deg``); default the case's geometry.root_angle_deg.
        method: "td" (time-domain runs), "hb" (the HB-N branch) or "both".
        integrator: "fehlberg78" (the sweep's default), "dopri5" or "cvode".
        threads: worker threads of the time-domain runs (>= 1; default the hardware's). The
            results do not depend on it.
        continue_runs: each run from the previous run's end state (``--continue``, sequential).
        descending: with continue_runs, from B down to A.
        harmonics: N of HB-N (1 to 64).
        allow_unstable_aero: run an ONERA set whose stall oscillator is not damped by itself.
        max_speeds: bound on N (the runs held in memory).

    Returns:
        SweepResult: the JSON fields as attributes, ``columns`` the rows as arrays.

    Raises:
        ValueError: a bad argument, with the command line's message (naming its option).
        SolverError: a time-domain run failed (the command's exit code 3; its message groups
            the failures by reason).
    """
    if not isinstance(speeds_m_s, str):
        low, high, count = speeds_m_s
        speeds_m_s = f"{float(low)!r}:{float(high)!r}:{int(count)}"
    if root_angles_deg is not None and not isinstance(root_angles_deg, str):
        root_angles_deg = ",".join(repr(float(a)) for a in root_angles_deg)
    text = _core.sweep(case._loaded, speeds_m_s, root_angles_deg, str(method), str(integrator),
                       None if threads is None else int(threads), bool(continue_runs), bool(descending),
                       int(harmonics), bool(allow_unstable_aero), int(max_speeds))
    return SweepResult(_json.loads(text))
