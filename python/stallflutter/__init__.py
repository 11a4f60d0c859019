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
import os as _os
import tempfile as _tempfile
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _core

__all__ = ["BranchResult", "Case", "FloquetResult", "LinearResult", "Result", "SimulationResult", "SolverError",
           "SweepResult", "columns", "continue_branch", "crosscheck", "fit", "floquet", "fourier", "hb", "hbn", "linear",
           "load_case", "loop", "modes", "simulate", "static", "study", "sweep"]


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
Progress = Optional[Callable[[float, float], Any]]


def _toml_text(key: str, value: Any, tables: bool = False) -> str:
    """A Python value as the TOML text of ``--set key=TEXT``: bool as true/false, a number with
    all its digits (repr), a string as a TOML string (quoted: any text, spaces included), a list
    or tuple as a TOML array; with ``tables`` (Case.from_dict) a dict as an inline table."""
    if tables and isinstance(value, Mapping):
        return "{" + ", ".join(f"{_toml_key(str(k))} = {_toml_text(f'{key}.{k}', v, True)}" for k, v in value.items()) + "}"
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
        return "[" + ", ".join(_toml_text(key, v, tables) for v in value) + "]"
    raise TypeError(f"override {key!r}: a {type(value).__name__} is not a TOML value (bool, int, float, str or a list)")


def _toml_key(key: str) -> str:
    """A TOML key: bare if it may be, else a quoted (JSON) string."""
    if key and all(c.isascii() and (c.isalnum() or c in "_-") for c in key):
        return key
    return _json.dumps(key)


def _toml_document(table: Mapping[str, Any]) -> str:
    """A dict of tables as a TOML document: one line per top-level key, tables inline."""
    if not isinstance(table, Mapping):
        raise TypeError(f"Case.from_dict: a {type(table).__name__} is not a dict of case tables")
    return "".join(f"{_toml_key(str(k))} = {_toml_text(str(k), v, True)}\n" for k, v in table.items())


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
        """The case file, as given to load_case ("<dict>" for Case.from_dict)."""
        return self._loaded.path

    @property
    def text(self) -> Optional[str]:
        """The TOML text of a case made by Case.from_dict (None for a case read from its file)."""
        return self._loaded.text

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
        """A new Case: this one's file (or text) with its overrides, then ``overrides`` (a dict of
        dotted keys, or "key=value" texts) and ``more`` (e.g. ``case.with_(**{"aero.stall.r10":
        0.3})``), validated as ``--set`` is. Raises ValueError with the command line's message."""
        texts = list(self.overrides) + _override_texts(overrides) + _override_texts(more)
        if self._loaded.text is not None:
            return Case(_core.load_case_text(self._loaded.text, self.path, texts))
        return load_case(self.path, texts)

    def to_dict(self) -> Dict[str, Any]:
        """The case file with its overrides applied, as nested dicts (tables) of TOML values:
        what the case reader validated, keys as in the file (docs/cases.md). ``Case.from_dict``
        of it is this case again."""
        import tomllib  # noqa: PLC0415 (Python 3.11)

        return tomllib.loads(_core.case_toml(self._loaded))

    @staticmethod
    def from_dict(table: Mapping[str, Any], overrides: Overrides = None, *, base_dir: Optional[str] = None) -> "Case":
        """A case from nested dicts with the keys of a case file (docs/cases.md), e.g.
        ``{"model": {"name": "w"}, "structure": {...}, "aero": {...}}``, validated by the case
        reader with the same messages (naming the case as ``<dict>``).

        Args:
            table: the case file's tables as dicts, values bool, int, float, str or lists.
            overrides: applied after, as in load_case.
            base_dir: the folder relative file keys (aero.polar.table_file, the modal CSV) are
                read from; default the current directory.

        Raises:
            ValueError: the case cannot be used as given (the case reader's message), or a value
                that is not a TOML value.
        """
        source = "<dict>" if base_dir is None else _os.path.join(str(base_dir), "<dict>")
        return Case(_core.load_case_text(_toml_document(table), source, _override_texts(overrides)))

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
        A strip-theory run has these columns (those of its monitor station), then the CSV's
        q3..qn, q3_rate_per_s..qn_rate_per_s (1/s), alpha_tip_deg and alpha_monitor_deg (deg).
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


def _optional_float(value: Any) -> Optional[float]:
    return None if value is None else float(value)


def _number_text(value: Any) -> str:
    """A number as an option's text with all its digits (an int as written: 5, not 5.0, so that
    the messages quote it as the command line would)."""
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    return repr(float(value))


def _range_text(values: Union[Tuple[float, float, int], str], flag: str) -> str:
    """(A, B, N) as the "A:B:N" text of ``flag``, or the text as given."""
    if isinstance(values, str):
        return values
    try:
        low, high, count = values
    except (TypeError, ValueError):
        raise ValueError(f"{flag} {values!r}: expected (A, B, N) or the text 'A:B:N'") from None
    return f"{_number_text(low)}:{_number_text(high)}:{int(count)}"


def _case_arguments(command: str, case: Case) -> List[str]:
    """The command and its CASE with the case's --set overrides (the case itself is handed to
    the command as it is, not read again)."""
    arguments = [command, case.path]
    for text in case.overrides:
        arguments += ["--set", text]
    return arguments


def _option(arguments: List[str], flag: str, value: Any) -> None:
    """Appends ``flag value`` unless value is None (a float with all its digits)."""
    if value is None:
        return
    if isinstance(value, bool):
        raise TypeError(f"{flag}: expected a number or text, not a bool")
    arguments += [flag, _number_text(value) if isinstance(value, float) else str(value)]


def _flag(arguments: List[str], flag: str, value: bool) -> None:
    if value:
        arguments.append(flag)


def _command_json(case: Optional[Case], arguments: List[str], progress: Progress = None) -> Any:
    """Runs the command with --json on ``case`` and parses what it prints."""
    return _json.loads(_core.command(None if case is None else case._loaded, arguments + ["--json"], progress))


def simulate(case: Case, speed_m_s: Optional[float] = None, *, duration_s: Optional[float] = None,
             no_early_stop: bool = False, allow_unstable_aero: bool = False, integrator: str = "cvode",
             history: bool = True, progress: Progress = None) -> SimulationResult:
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
        progress: None, or a callable ``progress(t_s, duration_s)`` called about every 0.05 s
            on the calling thread with the simulated time so far (s) and the duration (s).

    Returns:
        SimulationResult: the JSON fields as attributes, ``history`` as numpy arrays.

    Raises:
        ValueError: a bad argument or a run the command refuses, with its message (naming the
            command line's flag: --speed, --duration, --integrator).
        SolverError: the run failed (the command's exit code 3).
        KeyboardInterrupt: Ctrl-C; the run stops within 2000 integrator steps.
    """
    text, columns = _core.simulate(case._loaded, _optional_float(speed_m_s), _optional_float(duration_s),
                                   bool(no_early_stop), bool(allow_unstable_aero), str(integrator), bool(history),
                                   progress)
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
          max_speeds: int = 100000, progress: Progress = None) -> SweepResult:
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
        progress: None, or a callable ``progress(done, total)`` called about every 0.05 s on
            the calling thread with the time-domain runs done and the runs in all.

    Returns:
        SweepResult: the JSON fields as attributes, ``columns`` the rows as arrays.

    Raises:
        ValueError: a bad argument, with the command line's message (naming its option).
        SolverError: a time-domain run failed (the command's exit code 3; its message groups
            the failures by reason).
        KeyboardInterrupt: Ctrl-C; the runs under way stop within 2000 integrator steps, the
            others do not start.
    """
    speeds_m_s = _range_text(speeds_m_s, "speeds_m_s")
    if root_angles_deg is not None and not isinstance(root_angles_deg, str):
        root_angles_deg = ",".join(repr(float(a)) for a in root_angles_deg)
    text = _core.sweep(case._loaded, speeds_m_s, root_angles_deg, str(method), str(integrator),
                       None if threads is None else int(threads), bool(continue_runs), bool(descending),
                       int(harmonics), bool(allow_unstable_aero), int(max_speeds), progress)
    return SweepResult(_json.loads(text))


class FloquetResult(Result):
    """What ``floquet`` returns: the Floquet analysis of the settled limit cycle, and
    ``simulation``, the run that settled it (a SimulationResult without history).

    Attributes:
        termination: "computed", or why there is no result ("integration_failed",
            "not_converged", ...).
        message: one sentence: the verdict, or why there is none.
        ok: whether the multipliers are there.
        stable: every non-trivial multiplier inside the unit circle (by stability_tolerance 1e-6).
        method: "krylov" (the dominant multipliers by Arnoldi on the monodromy operator) or
            "full_monodromy" (all of them, from the monodromy matrix).
        multipliers: complex numpy array, decreasing modulus: all 2n + aerodynamic states'
            (full_monodromy) or the trivial one and the converged dominant ones (krylov).
        trivial_multiplier: the multiplier nearest 1 (complex; 1 for an exact cycle).
        largest_nontrivial_modulus: |mu| of the largest other one (1).
        kink_crossings: switching-surface crossings of the period (saltations applied).
        products: monodromy-vector products (krylov) or the state size (full_monodromy).
        rhs_evaluations: the system's right-hand-side evaluations (the cost).
        closure_error: how well the sampled state and period close the orbit (1).
        monodromy: the monodromy matrix (numpy, full_monodromy only; else None).
    """

    __slots__ = ("simulation",)

    def __init__(self, fields: Dict[str, Any], simulation: SimulationResult) -> None:
        super().__init__(fields)
        object.__setattr__(self, "simulation", simulation)

    def to_dict(self) -> Dict[str, Any]:
        """The fields as a new dict (the arrays copied)."""
        import copy  # noqa: PLC0415

        return copy.deepcopy(self._fields)


def floquet(case: Case, speed_m_s: Optional[float] = None, *, method: str = "krylov",
            duration_s: Optional[float] = None, allow_unstable_aero: bool = False, integrator: str = "cvode",
            progress: Progress = None) -> FloquetResult:
    """The stability of the limit cycle at one speed: ``simulate``'s run to the settled cycle,
    then its Floquet multipliers (the eigenvalues of the monodromy matrix over one period, with
    the saltation at every kink of the stall polar), by ``method``.

    Args:
        case: from load_case (two-mode or strip theory).
        speed_m_s: airspeed (m/s); default the case's flow.speed_m_s.
        method: "krylov" (the default of simulate and sweep: the dominant multipliers, each
            monodromy-vector product one sensitivity integration over the period) or
            "full_monodromy" (the whole matrix, CVODE on the n + n^2 variational equations: the
            reference).
        duration_s, allow_unstable_aero, integrator, progress: as simulate's.

    Returns:
        FloquetResult.

    Raises:
        ValueError: a bad argument, with the command line's message.
        SolverError: the run failed, or did not settle into a limit cycle (termination: its
            outcome, e.g. "decayed").
    """
    text, fields = _core.floquet(case._loaded, _optional_float(speed_m_s), _optional_float(duration_s),
                                 bool(allow_unstable_aero), str(integrator), str(method), progress)
    run = SimulationResult(_json.loads(text), {})
    if fields is None:
        raise SolverError(run.outcome, f"no limit cycle to analyse at {run.speed_m_s:g} m/s: {run.termination}")
    return FloquetResult(fields, run)


def static(case: Case, speeds_m_s: Union[Tuple[float, float, int], str], *, max_speeds: int = 100000) -> Result:
    """The static aeroelastic equilibrium with stall at each of a range of airspeeds, with the
    divergence and stall-onset speeds: the ``static`` command (docs/commands.md).

    Args:
        case: from load_case (two-mode or strip theory).
        speeds_m_s: (A, B, N): N speeds from A to B m/s, or the "A:B:N" text (``--speeds``).
        max_speeds: bound on N.

    Returns:
        Result: the fields of ``static --json``: divergence_speed_m_s (m/s; None: none),
        stall_onset {found, speed_m_s, ...}, points (one dict per speed: speed_m_s, found, q1,
        q2, alpha_deg, twist_deg (deg), stalled); ``columns(result.points)`` as arrays.
    """
    arguments = _case_arguments("static", case) + ["--speeds", _range_text(speeds_m_s, "speeds_m_s")]
    _option(arguments, "--max-speeds", int(max_speeds))
    return Result(_command_json(case, arguments))


def columns(rows: Sequence[Mapping[str, Any]]) -> Dict[str, Any]:
    """A list of result rows (dicts with the same keys, e.g. ``static(...).points``) as one numpy
    array per key: float64 for numbers (NaN where None), str for texts, object otherwise."""
    return _columns(list(rows))


def hb(case: Case, *, amplitude: Optional[float] = None, amplitudes: Union[Tuple[float, float, int], str, None] = None,
       speed_m_s: Optional[float] = None, listing_constants: bool = False, max_iterations: int = 50,
       allow_unstable_aero: bool = False) -> Union[Result, List[Result]]:
    """The report's first-harmonic harmonic balance (HB-1) of a two-mode case: the ``hb``
    command (docs/commands.md). Give exactly one of amplitude, amplitudes and speed_m_s.

    Args:
        case: a two-mode case from load_case (strip theory: use ``hbn``).
        amplitude: solve at this prescribed amplitude (q2s, the torsion coordinate's sine
            amplitude), from the linear flutter point.
        amplitudes: (A, B, N) or "A:B:N": N amplitudes, each solve from the previous one.
        speed_m_s: solve at this airspeed (m/s), from the time domain's limit cycle there.
        listing_constants: the FLUTTER listing's constants (PI = 3.14159), its digits.
        max_iterations: Newton iterations per solve (>= 1).
        allow_unstable_aero: with speed_m_s, run the starting simulation even so.

    Returns:
        Result (amplitude, speed_m_s) or a list of them (amplitudes): the fields of
        ``hb --json`` (converged, speed_m_s, frequency_hz, ...).

    Raises:
        ValueError: bad or missing arguments, with the command line's message.
        SolverError: the harmonic balance did not converge.
    """
    arguments = _case_arguments("hb", case)
    _option(arguments, "--amplitude", _optional_float(amplitude))
    if amplitudes is not None:
        arguments += ["--amplitudes", _range_text(amplitudes, "amplitudes")]
    _option(arguments, "--speed", _optional_float(speed_m_s))
    _flag(arguments, "--listing-constants", listing_constants)
    _flag(arguments, "--allow-unstable-aero", allow_unstable_aero)
    _option(arguments, "--max-iterations", int(max_iterations))
    fields = _command_json(case, arguments)
    return [Result(f) for f in fields] if isinstance(fields, list) else Result(fields)


def hbn(case: Case, speed_m_s: Optional[float] = None, *, harmonics: int = 8, max_iterations: int = 50,
        allow_unstable_aero: bool = False, progress: Progress = None) -> Result:
    """The limit cycle at one speed by HB-N (N harmonics, the stall terms by alternating
    frequency-time), started from the settled time-domain cycle: for a strip-theory case the
    ``hb --method hbn`` command, for a two-mode case the HB-N column of ``crosscheck``.

    Args:
        case: from load_case.
        speed_m_s: airspeed (m/s); default the case's flow.speed_m_s.
        harmonics: N (1 to 64).
        max_iterations: Newton iterations (strip theory; >= 1).
        allow_unstable_aero: run the starting simulation with an ONERA set whose stall
            oscillator is not damped by itself.
        progress: as simulate's, for the starting run.

    Returns:
        Result: strip theory: the fields of ``hb --method hbn --json`` (converged, frequency_hz,
        modal_amplitudes, station_alpha_amplitudes_deg (deg), ...); two-mode: the ``hb`` object
        of ``crosscheck --json`` (available, frequency_hz, q1, q2, alpha_deg: {mean, amplitude1,
        phase1_deg, amplitude2, phase2_deg}, harmonics, ...).

    Raises:
        ValueError: a bad argument, with the command line's message.
        SolverError: no limit cycle to start from, or HB-N did not converge.
    """
    if not case.strip_theory:
        result = crosscheck(case, speed_m_s, harmonics=harmonics, allow_unstable_aero=allow_unstable_aero,
                            progress=progress)
        if not result.hb.get("available", False):
            raise SolverError("failed", f"HB-N at {result.td.get('speed_m_s')} m/s: "
                                        f"{result.hb.get('message', 'no solution')}")
        return Result(result.hb)
    arguments = _case_arguments("hb", case) + ["--method", "hbn", "--harmonics", str(int(harmonics))]
    _option(arguments, "--speed", _optional_float(speed_m_s if speed_m_s is not None else case.speed_m_s))
    _option(arguments, "--max-iterations", int(max_iterations))
    _flag(arguments, "--allow-unstable-aero", allow_unstable_aero)
    return Result(_command_json(case, arguments, progress))


def crosscheck(case: Case, speed_m_s: Optional[float] = None, *, harmonics: int = 8,
               allow_unstable_aero: bool = False, progress: Progress = None) -> Result:
    """The settled time-domain limit cycle at one speed, transformed, side by side with HB-N and
    (two-mode) the report's HB-1: the ``crosscheck`` command (docs/commands.md).

    Args:
        case: from load_case (two-mode or strip theory).
        speed_m_s: airspeed (m/s); default the case's flow.speed_m_s.
        harmonics: N of HB-N (1 to 64).
        allow_unstable_aero: run an ONERA set whose stall oscillator is not damped by itself.
        progress: as simulate's, for the time-domain run.

    Returns:
        Result: the fields of ``crosscheck --json``: td, hb (HB-N) and hb1 objects, each with
        frequency_hz (Hz) and the harmonics of q1, q2 and alpha_deg, and their differences;
        td.stability is the settled cycle's Floquet stability (stable, largest_multiplier_modulus,
        as simulate's).

    Raises:
        ValueError, SolverError: as the command's exit codes 2 and 3.
    """
    arguments = _case_arguments("crosscheck", case) + ["--harmonics", str(int(harmonics))]
    _option(arguments, "--speed", _optional_float(speed_m_s))
    _flag(arguments, "--allow-unstable-aero", allow_unstable_aero)
    return Result(_command_json(case, arguments, progress))


class BranchResult(Result):
    """What ``continue_branch`` returns: per root angle the HB-N branch's summary (the fields of
    ``sweep --method hb --json``'s hb_branches), and ``points``, the branch points inside the
    speed range as arrays (speed_m_s (m/s), frequency_hz (Hz), alpha_mean_deg,
    alpha_amplitude_deg (deg), q2_amplitude, stable (bool or None), root_angle_deg (deg), ...),
    in branch order (through folds: the speed is not monotonic)."""

    __slots__ = ("points",)

    def __init__(self, fields: Dict[str, Any]) -> None:
        super().__init__(fields)
        object.__setattr__(self, "points", _columns([r for r in fields["rows"] if r["method"] == "hb"]))


def continue_branch(case: Case, speed_range_m_s: Union[Tuple[float, float], str], *, harmonics: int = 8,
                    root_angles_deg: Union[Iterable[float], str, None] = None,
                    allow_unstable_aero: bool = False) -> BranchResult:
    """The limit-cycle branch in airspeed by HB-N continuation (pseudo-arclength, through folds),
    from the flutter point or a time-domain cycle, with the Floquet stability of its points:
    ``sweep --method hb`` over the range.

    Args:
        case: from load_case (two-mode or strip theory).
        speed_range_m_s: (A, B) in m/s, 0 < A < B, or the text "A:B".
        harmonics: N of HB-N (1 to 64).
        root_angles_deg: root angles (deg), or their "a,b" text; default the case's.
        allow_unstable_aero: as sweep's.

    Returns:
        BranchResult.
    """
    if isinstance(speed_range_m_s, str):
        low, _, high = speed_range_m_s.partition(":")
    else:
        low, high = speed_range_m_s
    result = sweep(case, f"{_number_text(low)}:{_number_text(high)}:2", root_angles_deg=root_angles_deg,
                   method="hb", harmonics=harmonics, allow_unstable_aero=allow_unstable_aero)
    return BranchResult(result.to_dict())


def _loop_file(loop: Union[str, "_os.PathLike[str]", Mapping[str, Any]], folder: str, name: str) -> str:
    """A loop given as a file (its path) or as arrays (columns of a loop file: at least
    "alpha_deg" and "cl", optionally "cm", "phase_deg" and others, e.g. what ``loop`` returns),
    the arrays written as a loop CSV into ``folder``."""
    if not isinstance(loop, Mapping):
        return _os.fspath(loop)
    if "alpha_deg" not in loop or "cl" not in loop:
        raise ValueError(f"loop {name}: arrays need at least 'alpha_deg' and 'cl' (given: {', '.join(map(str, loop))})")
    keys = [str(k) for k in loop]
    values = [[float(v) for v in loop[k]] for k in loop]
    if len({len(v) for v in values}) != 1:
        raise ValueError(f"loop {name}: the columns {', '.join(keys)} differ in length "
                         f"({', '.join(str(len(v)) for v in values)})")
    path = _os.path.join(folder, f"{name}.csv")
    with open(path, "w", encoding="utf-8") as out:
        out.write(",".join(keys) + "\n")
        for row in zip(*values):
            out.write(",".join(repr(v) for v in row) + "\n")
    return path


def _read_loop(path: str) -> Dict[str, Any]:
    """A loop CSV as one float64 array per column (its '#' lines skipped)."""
    import numpy  # noqa: PLC0415

    with open(path, encoding="utf-8") as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    names = lines[0].strip().split(",")
    table = numpy.array([[float(x) for x in line.strip().split(",")] for line in lines[1:]], dtype=numpy.float64)
    table = table.reshape(len(lines) - 1, len(names))
    return {name: table[:, k].copy() for k, name in enumerate(names)}


def loop(case: Case, mean_deg: float, amplitude_deg: float, reduced_frequency: float, *, cycles: int = 6,
         samples: int = 256, pitch_axis: float = 0.25, plunge_amplitude: float = 0.0, plunge_phase_deg: float = 0.0,
         model: str = "time-domain", allow_unstable_aero: bool = False,
         out: Optional[str] = None) -> Dict[str, Any]:
    """The ONERA loads of the case's aerofoil in prescribed sinusoidal pitch (and plunge)
    motion, theta = mean + amplitude sin(phi): the ``loop`` command (docs/identification.md).

    Args:
        case: from load_case.
        mean_deg, amplitude_deg: the pitch motion (deg).
        reduced_frequency: k = omega b / U (1).
        cycles: cycles integrated from rest, the last one sampled (>= 1).
        samples: samples of the last cycle, uniform in phase (>= 8).
        pitch_axis: chords aft of the leading edge.
        plunge_amplitude: h / b at the pitch axis (up); plunge_phase_deg its lead (deg).
        model: "time-domain" (the instantaneous law, integrated) or "report" (the report's
            frozen-coefficient closed form; break-point polar).
        allow_unstable_aero: compute an ONERA set whose stall oscillator is not self-damped.
        out: also keep the loop file here (written atomically); default none.

    Returns:
        dict: one float64 array per column of the loop file: phase_deg (deg), alpha_deg (deg),
        cl, cm (about the quarter chord), cl1, cl2, cm1, cm2 (linear and stall parts).
    """
    with _tempfile.TemporaryDirectory(prefix="stallflutter-loop-") as folder:
        path = _os.fspath(out) if out is not None else _os.path.join(folder, "loop.csv")
        arguments = _case_arguments("loop", case) + [
            "--mean-deg", _number_text(mean_deg), "--amplitude-deg", _number_text(amplitude_deg),
            "--reduced-frequency", _number_text(reduced_frequency), "--cycles", str(int(cycles)),
            "--samples", str(int(samples)), "--pitch-axis", _number_text(pitch_axis),
            "--plunge-amplitude", _number_text(plunge_amplitude), "--plunge-phase-deg", _number_text(plunge_phase_deg),
            "--model", str(model), "--out", path]
        _flag(arguments, "--allow-unstable-aero", allow_unstable_aero)
        _core.command(case._loaded, arguments, None)
        return _read_loop(path)


def fourier(loop: Union[str, "_os.PathLike[str]", Mapping[str, Any]], *, mean_deg: Optional[float] = None,
            amplitude_deg: Optional[float] = None, row_phase: bool = False) -> Result:
    """Mean, first and second harmonics of a loop in the motion's phase: the ``fourier``
    command (docs/identification.md).

    Args:
        loop: a loop file, or its columns as arrays ({"alpha_deg", "cl", optionally "cm",
            "phase_deg"}, e.g. what ``loop`` returns).
        mean_deg, amplitude_deg: the motion's angle of attack (deg); default from alpha's range.
        row_phase: the report's FOURIER: the row index as the phase.

    Returns:
        Result: the fields of ``fourier --json``.
    """
    with _tempfile.TemporaryDirectory(prefix="stallflutter-fourier-") as folder:
        arguments = ["fourier", _loop_file(loop, folder, "loop")]
        _option(arguments, "--mean-deg", _optional_float(mean_deg))
        _option(arguments, "--amplitude-deg", _optional_float(amplitude_deg))
        _flag(arguments, "--row-phase", row_phase)
        return Result(_command_json(None, arguments))


Loop = Union[str, "_os.PathLike[str]", Mapping[str, Any]]


def fit(case: Case, loops: Union[Loop, Sequence[Loop]], *, coefficients: Optional[Iterable[str]] = None,
        motions: Optional[Iterable[Tuple[int, float, float, float]]] = None,
        reduced_frequency: Optional[float] = None, admissible: bool = False, admissible_range: str = "loops",
        model: str = "time-domain", weight_cm: float = 0.0, max_iterations: int = 100,
        condition_limit: float = 1e8, out: Optional[str] = None, loops_out: Optional[str] = None) -> Result:
    """The ONERA stall coefficients r10 ... r32 fitted to one or more measured loops by
    Levenberg-Marquardt: the ``fit`` command (docs/identification.md).

    Args:
        case: the case whose aerofoil and starting coefficients are fitted.
        loops: a loop (file or arrays, as fourier takes) or a list of them.
        coefficients: the coefficients to fit, e.g. ["r10", "r12"] (default all six).
        motions: per loop, (index into loops, A0, AV, K): alpha = A0 + AV sin(phi) deg, reduced
            frequency K (``--motion``); loops without one take reduced_frequency and their mean
            and amplitude from alpha's range.
        reduced_frequency: k of the loops without a motion.
        admissible: fit exp-parametrised end values, so that r1 > 0 and r2 > 0 on the range.
        admissible_range: "loops" or "simulation".
        model: "time-domain" or "report".
        weight_cm: weight of the moment residuals (0: lift only).
        max_iterations, condition_limit: as the command's.
        out: write the case with the fitted [aero.stall] here (needs a case read from a file).
        loops_out: write the measured and fitted loads here (CSV).

    Returns:
        Result: the fields of ``fit --json`` (termination, coefficients, standard errors,
        covariance, residuals, admissibility).
    """
    if isinstance(loops, (str, _os.PathLike, Mapping)):
        loops = [loops]
    with _tempfile.TemporaryDirectory(prefix="stallflutter-fit-") as folder:
        files = [_loop_file(l, folder, f"loop{i + 1}") for i, l in enumerate(loops)]
        arguments = _case_arguments("fit", case) + files
        if coefficients is not None:
            arguments += ["--fit", ",".join(str(c) for c in coefficients)]
        for index, a0, av, k in motions or ():
            arguments += ["--motion", f"{files[int(index)]}:{_number_text(a0)}:{_number_text(av)}:{_number_text(k)}"]
        _option(arguments, "--reduced-frequency", _optional_float(reduced_frequency))
        _flag(arguments, "--admissible", admissible)
        arguments += ["--admissible-range", str(admissible_range), "--model", str(model),
                      "--weight-cm", _number_text(weight_cm), "--max-iterations", str(int(max_iterations)),
                      "--condition-limit", _number_text(condition_limit)]
        if out is not None:
            if case.text is not None:
                raise ValueError("fit out=...: the fitted case file is the case's file with [aero.stall] replaced; "
                                 "a case made by Case.from_dict has no file (load it with load_case)")
            arguments += ["--out", _os.fspath(out)]
        if loops_out is not None:
            arguments += ["--loops-out", _os.fspath(loops_out)]
        return Result(_command_json(case, arguments))


def modes(case: Case, *, stations: Optional[int] = None, basis: str = "coupled", out: Optional[str] = None) -> Result:
    """The natural frequencies of the case's structure and, for a cantilever, its modes: the
    ``modes`` command (docs/commands.md).

    Args:
        case: from load_case.
        stations: span stations of the modal CSV (2 to 100000; default 201).
        basis: "coupled" (the natural modes) or "assumed" (the Rayleigh-Ritz modes).
        out: write the modes as a modal CSV (docs/cases.md) here.

    Returns:
        Result: the fields of ``modes --json`` (the frequencies in Hz and rad/s, ...).
    """
    arguments = _case_arguments("modes", case) + ["--basis", str(basis)]
    _option(arguments, "--stations", None if stations is None else int(stations))
    if out is not None:
        arguments += ["--out", _os.fspath(out)]
    return Result(_command_json(case, arguments))


def study(path: Union[str, "_os.PathLike[str]"], *, out: Optional[str] = None, threads: Optional[int] = None,
          resume: bool = False) -> Result:
    """An uncertainty study (docs/studies.md): the ``study`` command. The samples are written to
    ``out`` (default STUDY.samples.csv beside the study file) as they complete.

    Args:
        path: the study file (TOML).
        out: the samples' CSV.
        threads: worker threads (0 or None: the hardware's).
        resume: go on from out + ".part" (an interrupted study).

    Returns:
        Result: the summary (``study --json``): per output its statistics, the sensitivities.

    Raises:
        ValueError: a bad study file, with the command line's message.
        KeyboardInterrupt: Ctrl-C; the samples under way finish, the file stays as out.part
            for ``resume=True``.
    """
    arguments = ["study", _os.fspath(path)]
    if out is not None:
        arguments += ["--out", _os.fspath(out)]
    _option(arguments, "--threads", None if threads is None else int(threads))
    _flag(arguments, "--resume", resume)
    return Result(_command_json(None, arguments))
