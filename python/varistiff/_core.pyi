"""Type stubs of the PyO3 extension ``varistiff._core`` (thin glue over varistiff-core)."""

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
OBSERVER_DEFAULT_GAIN: float

class Element:
    @staticmethod
    def from_spec(spec: dict[str, Any]) -> Element: ...
    def spec(self) -> dict[str, Any]: ...
    def cam_spline(self) -> tuple[list[float], list[float], list[float]] | None: ...
    @property
    def kind(self) -> str: ...
    @property
    def sigma_range(self) -> tuple[float, float]: ...
    @property
    def sigma_stiffest(self) -> float: ...
    @property
    def phi_max_overall(self) -> float: ...
    def phi_max(self, sigma: float) -> float: ...
    def sigma_from_fraction(self, fraction: float) -> float: ...
    def evaluate(
        self, phi: npt.NDArray[np.float64], sigma: npt.NDArray[np.float64]
    ) -> dict[str, npt.NDArray[np.float64]]: ...

def element_kinds() -> dict[str, Any]: ...

class Joint:
    def __init__(
        self,
        element: Element,
        j_theta: float,
        j_q: float,
        j_c: float = 0.0,
        j_r: float = 0.0,
        j_sigma: float = 0.0,
        gear_ratio: float = 100.0,
        tau_theta_max: float = ...,
        dtheta_max: float = ...,
        dsigma_max: float = ...,
    ) -> None: ...
    @staticmethod
    def builtin(name: str) -> Joint: ...
    @staticmethod
    def builtin_names() -> list[str]: ...
    @property
    def element(self) -> Element: ...
    def inertias(self) -> dict[str, float]: ...
    def limits(self) -> dict[str, float]: ...
    def deflection_armature(self, phi: float, sigma: float) -> float: ...

class GainScheduler:
    def __init__(
        self,
        gains_min: list[float] | None = None,
        gains_max: list[float] | None = None,
        xi: list[float] | None = None,
        ratios: list[float] | None = None,
        max_iter: int = 40,
    ) -> None: ...
    def schedule(
        self,
        j_theta: float,
        j_q: float,
        k_phi: float,
        dg_dq: float = 0.0,
        damping: float = 0.0,
        k_tot: float | None = None,
    ) -> dict[str, Any]: ...
    def cost(
        self,
        gains: list[float],
        j_theta: float,
        j_q: float,
        k_phi: float,
        dg_dq: float = 0.0,
        damping: float = 0.0,
    ) -> float: ...
    def set_warm_start(self, gains: list[float]) -> None: ...
    def reset(self) -> None: ...

def linearise(
    j_theta: float, j_q: float, k_phi: float, dg_dq: float = 0.0, damping: float = 0.0
) -> dict[str, Any]: ...
def solve_preset(element: Element, tau_d: float, k_d: float) -> tuple[float, float]: ...
def stiffness_range_at_torque(element: Element, tau: float) -> tuple[float, float]: ...
def deflection_for_torque(element: Element, tau: float, sigma: float) -> float: ...
def torque_range_at_sigma(element: Element, sigma: float) -> tuple[float, float]: ...

#: (end-stop hits, plant evaluations, accepted steps, rejected steps, largest step in s)
_Counts = tuple[int, int, int, int, float]
_Outcome = tuple[dict[str, npt.NDArray[np.float64]], str | None, str | None, _Counts]
# simulate(..., buffer=True): the log as one (signals x samples) array, rows SIGNAL_NAMES
_BufferOutcome = tuple[npt.NDArray[np.float64], str | None, str | None, _Counts]

class RunControl:
    """Cancel flag and progress counter shared with a running simulation or batch."""

    def __init__(self) -> None: ...
    def cancel(self) -> None: ...
    @property
    def cancelled(self) -> bool: ...
    @property
    def periods_done(self) -> int: ...

def check_tolerance(rtol: float, atol: float) -> None: ...
class ParsedSpec:
    """A run's spec parsed once (parse_spec); simulate takes it instead of the dict."""

def parse_spec(spec: dict[str, Any]) -> ParsedSpec: ...

INLINE_STEPS: int  # physics steps up to which simulate runs on the calling thread

def simulate(
    joint: Joint,
    spec: dict[str, Any] | ParsedSpec,
    controller_joint: Joint | None = None,
    py_controller: Callable[[dict[str, float], dict[str, float]], Any] | None = None,
    control: RunControl | None = None,
    stream: tuple[int, Callable[[dict[str, npt.NDArray[np.float64]]], Any]] | None = None,
    buffer: bool = False,
) -> _Outcome | _BufferOutcome: ...
def simulate_batch(
    joints: list[Joint],
    specs: list[dict[str, Any]],
    controller_joints: list[Joint] | None = None,
    control: RunControl | None = None,
) -> tuple[list[_Outcome], bool]: ...

_RobotOutcome = tuple[
    dict[str, npt.NDArray[np.float64]],
    list[str],
    str | None,
    str | None,
    _Counts,
    dict[str, Any] | None,
]

def simulate_robot(
    urdf: str,
    joints: list[Joint],
    sigma: list[float],
    q0: list[float],
    controller: dict[str, Any] | str,
    *,
    q1: list[float] | None = None,
    t0: float | None = None,  # None: the core's move timing (RobotRunSpec)
    move_duration: float | None = None,
    model: str | None = None,
    duration: float | None = None,
    control_rate: float | None = None,
    physics_rate: float | None = None,
    integrator: str | None = None,
    spring_damping: float = 0.0,
    impact: tuple[int, float, float, float] | None = None,
    gravity: tuple[float, float, float] | None = None,
    noise: dict[str, Any] | None = None,
    log_every: int = 1,
    control: RunControl | None = None,
    stream: tuple[int, Callable[[dict[str, npt.NDArray[np.float64]]], Any]] | None = None,
    dissipation: dict[str, Any] | None = None,
    controller_urdf: str | None = None,
    controller_joints: list[Joint] | None = None,
    observer_gain: float | None = None,
    observer_threshold: float | list[float] | None = None,
    observer_band: tuple[float, float] | None = None,
    reaction: str = "none",
    observer_torque: str = "deflection",
    rtol: float | None = None,
    atol: float | None = None,
    disturbances: list[tuple[int, dict[str, Any]]] | None = None,
) -> _RobotOutcome: ...
class RobotController:
    def __init__(
        self,
        urdf: str,
        joints: list[Joint],
        sigma: list[float],
        q0: list[float],
        controller: dict[str, Any] | str,
        *,
        q1: list[float] | None = None,
        t0: float | None = None,  # None: the core's move timing (RobotRunSpec)
        move_duration: float | None = None,
        model: str | None = None,
        gravity: tuple[float, float, float] | None = None,
        control_rate: float | None = None,
        observer_gain: float | None = None,
        observer_threshold: list[float] | None = None,
        observer_band: tuple[float, float] | None = None,
        reaction: str = "none",
        observer_torque: str = "deflection",
    ) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def has_observer(self) -> bool: ...
    @property
    def residual(self) -> list[float] | None: ...
    @property
    def residual_filtered(self) -> list[float] | None: ...
    @property
    def spring_torque(self) -> list[float] | None: ...
    @property
    def observer_threshold(self) -> list[float] | None: ...
    @property
    def detection(self) -> tuple[float, int, float, float] | None: ...
    @property
    def peak_ratio(self) -> float: ...
    def auto_threshold(self) -> list[float] | None: ...
    def step(
        self,
        t: float,
        theta: npt.NDArray[np.float64],
        q: npt.NDArray[np.float64],
        sigma: npt.NDArray[np.float64],
        dtheta: npt.NDArray[np.float64],
        dq: npt.NDArray[np.float64],
        q_d: list[float] | None = None,
        joint_torque: npt.NDArray[np.float64] | None = None,
    ) -> npt.NDArray[np.float64]: ...
    @property
    def sigma_d(self) -> list[float]: ...
    def reset(self) -> None: ...

# Stepped plants and controllers (crates/varistiff-python/src/plant.rs, robot_plant.rs,
# vector_plant.rs): the core's JointStepper / RobotStepper and simulate's controllers.
class JointPlant:
    def __init__(self, joint: Joint, spec: dict[str, Any]) -> None: ...
    def reset(self, state: list[float] | None = None, seed: int | None = None) -> None: ...
    @property
    def t(self) -> float: ...
    @property
    def physics_dt(self) -> float: ...
    def state(self) -> list[float]: ...
    def energies(self) -> tuple[float, float, int]: ...
    def measure(self) -> list[float]: ...
    def step(self, tau_theta: float, sigma_d: float, duration: float) -> None: ...

class JointController:
    def __init__(
        self, joint: Joint, spec: dict[str, Any], controller_joint: Joint | None = None
    ) -> None: ...
    def reset(self) -> None: ...
    def step(self, m: list[float], q_d: float | None = None) -> list[float]: ...

class RobotPlant:
    def __init__(
        self,
        urdf: str,
        joints: list[Joint],
        sigma: list[float],
        q0: list[float],
        *,
        model: str | None = None,
        gravity: tuple[float, float, float] | None = None,
        physics_rate: float | None = None,
        integrator: str | None = None,
        rtol: float | None = None,
        atol: float | None = None,
        spring_damping: float = 0.0,
        dissipation: dict[str, Any] | None = None,
        noise: dict[str, Any] | None = None,
        impact: tuple[int, float, float, float] | None = None,
        disturbances: list[tuple[int, dict[str, Any]]] | None = None,
    ) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def t(self) -> float: ...
    @property
    def physics_dt(self) -> float: ...
    def reset(self, state: list[float] | None = None, seed: int | None = None) -> None: ...
    def state(self) -> npt.NDArray[np.float64]: ...
    def joint_torque(self) -> npt.NDArray[np.float64]: ...
    def measure(self) -> tuple[float, npt.NDArray[np.float64]]: ...
    def step(
        self,
        tau_theta: npt.NDArray[np.float64],
        sigma_d: npt.NDArray[np.float64],
        duration: float,
    ) -> None: ...

class VectorPlant:
    @staticmethod
    def joints(
        joints: list[Joint], specs: list[dict[str, Any]], threads: int | None = None
    ) -> VectorPlant: ...
    @staticmethod
    def robots(
        urdf: str,
        joints: list[list[Joint]],
        sigma: list[list[float]],
        q0: list[list[float]],
        *,
        model: str | None = None,
        gravity: tuple[float, float, float] | None = None,
        physics_rate: float | None = None,
        integrator: str | None = None,
        rtol: float | None = None,
        atol: float | None = None,
        spring_damping: float = 0.0,
        dissipation: dict[str, Any] | None = None,
        noise: dict[str, Any] | None = None,
        threads: int | None = None,
    ) -> VectorPlant: ...
    def __len__(self) -> int: ...
    @property
    def n(self) -> int: ...
    @property
    def physics_dt(self) -> float: ...
    def status(self) -> bytes: ...
    def errors(self) -> list[str | None]: ...
    def reset(
        self,
        states: npt.NDArray[np.float64] | None = None,
        seed: int | None = None,
        mask: list[bool] | None = None,
        seeds: list[int] | None = None,
    ) -> None: ...
    def step(
        self,
        tau_theta: npt.NDArray[np.float64],
        sigma_d: npt.NDArray[np.float64],
        duration: float,
        state_out: npt.NDArray[np.float64],
        status_out: npt.NDArray[np.uint8],
    ) -> None: ...
    def state_into(self, out: npt.NDArray[np.float64]) -> None: ...
    def measure_into(self, out: npt.NDArray[np.float64]) -> None: ...

def robot_gains(
    urdf: str,
    joints: list[Joint],
    sigma: list[float],
    q: list[float],
    controller: dict[str, Any] | str,
    model: str | None = None,
    control_rate: float | None = None,
) -> tuple[list[list[list[float]]], list[float], list[float], list[bool]]: ...
def write_csv(
    path: str,
    buffer: npt.NDArray[np.float64],
    rows: list[int],
    header: str | None = None,
    append: bool = False,
) -> int:
    """Writes rows ``rows`` of ``buffer`` (signals x samples, C-contiguous) as CSV columns,
    numbers in their shortest exact form; returns the samples written."""

class RigidBody:
    """A kinematic tree of revolute joints (read from URDF) with its dynamics workspace.

    Vectors have length ``n`` (q in rad, dq in rad/s, ddq in rad/s^2, tau in N m);
    non-finite or wrongly sized inputs raise ``ParameterError``.
    """

    @staticmethod
    def from_urdf(path: str) -> RigidBody: ...
    @staticmethod
    def from_urdf_str(xml: str) -> RigidBody: ...
    @staticmethod
    def single_link(name: str, m: float, l: float, j_q: float) -> RigidBody: ...
    @property
    def name(self) -> str: ...
    @property
    def n(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def urdf_path(self) -> str | None: ...
    @property
    def gravity_vector(self) -> tuple[float, float, float]: ...
    def with_gravity(self, g: Sequence[float]) -> RigidBody: ...
    def mass_matrix(
        self, q: Sequence[float] | npt.NDArray[np.float64]
    ) -> npt.NDArray[np.float64]: ...
    def rnea(
        self,
        q: Sequence[float] | npt.NDArray[np.float64],
        dq: Sequence[float] | npt.NDArray[np.float64],
        ddq: Sequence[float] | npt.NDArray[np.float64],
    ) -> npt.NDArray[np.float64]: ...
    def nonlinear_effects(
        self,
        q: Sequence[float] | npt.NDArray[np.float64],
        dq: Sequence[float] | npt.NDArray[np.float64],
    ) -> npt.NDArray[np.float64]: ...
    def gravity(self, q: Sequence[float] | npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def gravity_jacobian(
        self, q: Sequence[float] | npt.NDArray[np.float64]
    ) -> npt.NDArray[np.float64]: ...
    def aba(
        self,
        q: Sequence[float] | npt.NDArray[np.float64],
        dq: Sequence[float] | npt.NDArray[np.float64],
        tau: Sequence[float] | npt.NDArray[np.float64],
        armature: Sequence[float] | npt.NDArray[np.float64] | None = None,
    ) -> npt.NDArray[np.float64]: ...
    def kinetic_energy(
        self,
        q: Sequence[float] | npt.NDArray[np.float64],
        dq: Sequence[float] | npt.NDArray[np.float64],
    ) -> float: ...
    def potential_energy(self, q: Sequence[float] | npt.NDArray[np.float64]) -> float: ...
SIGNAL_NAMES: tuple[str, ...]
SIGNALS: tuple[tuple[str, str, str], ...]
ROBOT_JOINT_SIGNALS: tuple[str, ...]
ROBOT_TOTAL_SIGNALS: tuple[str, ...]

def parse_config(section: str, value: dict[str, Any]) -> Any: ...
def config_defaults() -> dict[str, Any]: ...
