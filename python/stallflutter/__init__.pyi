# Type stubs of the package stallflutter (docs/python.md), for editors and type checkers.
from typing import Any, Callable, Dict, Iterable, KeysView, List, Mapping, Optional, Sequence, Tuple, Union

import numpy
import numpy.typing

Overrides = Union[Mapping[str, Any], Iterable[str], None]
Progress = Optional[Callable[[float, float], Any]]
"""progress(done, total): simulated seconds of the duration, or runs done of the runs."""
Loop = Union[str, Any, Mapping[str, Any]]
"""A loop file's path, or its columns as arrays (alpha_deg (deg), cl, optionally cm, phase_deg)."""

class SolverError(RuntimeError):
    termination: str
    """How the solve ended, e.g. "failed" (a simulation's outcome)."""
    message: str
    """The command line's one-line message."""
    def __init__(self, termination: str, message: str) -> None: ...

class Case:
    @property
    def path(self) -> str: ...
    @property
    def overrides(self) -> Tuple[str, ...]: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def speed_m_s(self) -> Optional[float]:
        """flow.speed_m_s (m/s)."""
    @property
    def strip_theory(self) -> bool: ...
    @property
    def text(self) -> Optional[str]:
        """A from_dict case's TOML text; None for a case read from its file."""
    def with_(self, overrides: Overrides = None, /, **more: Any) -> Case: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @staticmethod
    def from_dict(table: Mapping[str, Any], overrides: Overrides = None, *, base_dir: Optional[str] = None) -> Case: ...

def load_case(path: str, overrides: Overrides = None) -> Case: ...

class Result:
    def __getattr__(self, name: str) -> Any: ...
    def keys(self) -> KeysView[str]: ...
    def to_dict(self) -> Dict[str, Any]: ...

class SimulationResult(Result):
    outcome: str
    termination: str
    speed_m_s: float
    """m/s"""
    frequency_hz: Optional[float]
    """Hz; None unless outcome is "limit_cycle"."""
    reduced_frequency: Optional[float]
    period_s: Optional[float]
    """s"""
    q1_mean: Optional[float]
    q1_amplitude: Optional[float]
    q1_half_range: Optional[float]
    q2_mean: Optional[float]
    q2_amplitude: Optional[float]
    q2_half_range: Optional[float]
    alpha_mean_deg: Optional[float]
    """deg"""
    alpha_amplitude_deg: Optional[float]
    """deg"""
    alpha_half_range_deg: Optional[float]
    """deg"""
    cl_mean: Optional[float]
    cl_amplitude: Optional[float]
    cl_half_range: Optional[float]
    cm_mean: Optional[float]
    cm_amplitude: Optional[float]
    cm_half_range: Optional[float]
    cycles: int
    steps: int
    rhs_evaluations: int
    rejected_steps: int
    restarts: int
    wall_time_s: float
    """s"""
    end_time_s: float
    """s"""
    event_time_s: float
    """s"""
    static_equilibrium: Dict[str, Any]
    stability: Optional[Dict[str, Any]]
    history: Dict[str, numpy.typing.NDArray[numpy.float64]]
    """One array per history CSV column: t_s (s), tau, q1, q2, q1_rate_per_s, q2_rate_per_s (1/s),
    h_m (m), theta_deg, alpha_deg (deg), cl, cm, cl2, cm2; strip cases also q3..qn, their rates
    (1/s), alpha_tip_deg and alpha_monitor_deg (deg)."""
    def history_frame(self) -> Any: ...

class LinearResult(Result):
    flutter_found: bool
    flutter_speed_m_s: Optional[float]
    """m/s"""
    flutter_speed_nondimensional: Optional[float]
    flutter_frequency_hz: Optional[float]
    """Hz"""
    flutter_reduced_frequency: Optional[float]
    flutter_message: Optional[str]
    divergence_speed_m_s: Optional[float]
    """m/s; None: no divergence."""
    stall_onset_speed_m_s: Optional[float]
    """m/s"""
    pk: Dict[str, Any]

def simulate(case: Case, speed_m_s: Optional[float] = None, *, duration_s: Optional[float] = None,
             no_early_stop: bool = False, allow_unstable_aero: bool = False, integrator: str = "cvode",
             history: bool = True, progress: Progress = None) -> SimulationResult:
    """Time-domain simulation at speed_m_s (m/s) for duration_s (s): the simulate command."""

def linear(case: Case, *, speed_range_m_s: Union[Tuple[float, float], str, None] = None) -> LinearResult:
    """Linear flutter (m/s, Hz), divergence and stall-onset speeds (m/s): the linear command."""

class SweepResult(Result):
    linear_flutter_speed_m_s: Optional[float]
    """m/s"""
    divergence_speed_m_s: Optional[float]
    """m/s"""
    stall_onset_speed_m_s: Dict[str, Optional[float]]
    """m/s, per root angle"""
    rows: list
    hb_branches: Optional[Dict[str, Any]]
    columns: Dict[str, numpy.ndarray]
    """The rows as arrays: speed_m_s (m/s), frequency_hz (Hz), alpha_mean_deg (deg), ..."""

def sweep(case: Case, speeds_m_s: Union[Tuple[float, float, int], str], *,
          root_angles_deg: Union[Iterable[float], str, None] = None, method: str = "td",
          integrator: str = "fehlberg78", threads: Optional[int] = None, continue_runs: bool = False,
          descending: bool = False, harmonics: int = 8, allow_unstable_aero: bool = False,
          max_speeds: int = 100000, progress: Progress = None) -> SweepResult:
    """The sweep command over speeds_m_s (m/s) and root_angles_deg (deg)."""

class FloquetResult(Result):
    termination: str
    message: str
    ok: bool
    stable: bool
    method: str
    """"krylov" or "full_monodromy"."""
    multipliers: numpy.typing.NDArray[numpy.complex128]
    """Decreasing modulus."""
    trivial_multiplier: complex
    largest_nontrivial_modulus: float
    kink_crossings: int
    products: int
    rhs_evaluations: int
    closure_error: float
    monodromy: Optional[numpy.typing.NDArray[numpy.float64]]
    simulation: SimulationResult

def floquet(case: Case, speed_m_s: Optional[float] = None, *, method: str = "krylov",
            duration_s: Optional[float] = None, allow_unstable_aero: bool = False, integrator: str = "cvode",
            progress: Progress = None) -> FloquetResult:
    """The settled cycle's Floquet multipliers at speed_m_s (m/s)."""

def static(case: Case, speeds_m_s: Union[Tuple[float, float, int], str], *, max_speeds: int = 100000) -> Result:
    """The static command over speeds_m_s (m/s)."""

def columns(rows: Sequence[Mapping[str, Any]]) -> Dict[str, numpy.ndarray]: ...

def hb(case: Case, *, amplitude: Optional[float] = None, amplitudes: Union[Tuple[float, float, int], str, None] = None,
       speed_m_s: Optional[float] = None, listing_constants: bool = False, max_iterations: int = 50,
       allow_unstable_aero: bool = False) -> Union[Result, List[Result]]:
    """The report's HB-1: the hb command (speed_m_s in m/s)."""

def hbn(case: Case, speed_m_s: Optional[float] = None, *, harmonics: int = 8, max_iterations: int = 50,
        allow_unstable_aero: bool = False, progress: Progress = None) -> Result:
    """HB-N at speed_m_s (m/s) from the settled cycle."""

def crosscheck(case: Case, speed_m_s: Optional[float] = None, *, harmonics: int = 8,
               allow_unstable_aero: bool = False, progress: Progress = None) -> Result:
    """The crosscheck command at speed_m_s (m/s)."""

class BranchResult(Result):
    rows: list
    hb_branches: Optional[Dict[str, Any]]
    points: Dict[str, numpy.ndarray]
    """The branch points as arrays: speed_m_s (m/s), frequency_hz (Hz), alpha_amplitude_deg (deg), stable, ..."""

def continue_branch(case: Case, speed_range_m_s: Union[Tuple[float, float], str], *, harmonics: int = 8,
                    root_angles_deg: Union[Iterable[float], str, None] = None,
                    allow_unstable_aero: bool = False) -> BranchResult:
    """The HB-N branch over speed_range_m_s (m/s)."""

def loop(case: Case, mean_deg: float, amplitude_deg: float, reduced_frequency: float, *, cycles: int = 6,
         samples: int = 256, pitch_axis: float = 0.25, plunge_amplitude: float = 0.0, plunge_phase_deg: float = 0.0,
         model: str = "time-domain", allow_unstable_aero: bool = False,
         out: Optional[str] = None) -> Dict[str, numpy.typing.NDArray[numpy.float64]]:
    """The loop command: one array per loop-file column (phase_deg, alpha_deg in deg, cl, cm, ...)."""

def fourier(loop: Loop, *, mean_deg: Optional[float] = None, amplitude_deg: Optional[float] = None,
            row_phase: bool = False) -> Result:
    """The fourier command (angles in deg)."""

def fit(case: Case, loops: Union[Loop, Sequence[Loop]], *, coefficients: Optional[Iterable[str]] = None,
        motions: Optional[Iterable[Tuple[int, float, float, float]]] = None,
        reduced_frequency: Optional[float] = None, admissible: bool = False, admissible_range: str = "loops",
        model: str = "time-domain", weight_cm: float = 0.0, max_iterations: int = 100,
        condition_limit: float = 1e8, out: Optional[str] = None, loops_out: Optional[str] = None) -> Result:
    """The fit command; motions: (loop index, A0 deg, AV deg, k)."""

def modes(case: Case, *, stations: Optional[int] = None, basis: str = "coupled", out: Optional[str] = None) -> Result:
    """The modes command (frequencies in Hz and rad/s)."""

def study(path: str, *, out: Optional[str] = None, threads: Optional[int] = None, resume: bool = False) -> Result:
    """The study command: its summary."""
