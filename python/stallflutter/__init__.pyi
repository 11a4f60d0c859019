# Type stubs of the package stallflutter (docs/python.md), for editors and type checkers.
from typing import Any, Dict, Iterable, KeysView, Mapping, Optional, Tuple, Union

import numpy
import numpy.typing

Overrides = Union[Mapping[str, Any], Iterable[str], None]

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
    def with_(self, overrides: Overrides = None, /, **more: Any) -> Case: ...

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
    h_m (m), theta_deg, alpha_deg (deg), cl, cm, cl2, cm2."""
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
             history: bool = True) -> SimulationResult:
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
          max_speeds: int = 100000) -> SweepResult:
    """The sweep command over speeds_m_s (m/s) and root_angles_deg (deg)."""
