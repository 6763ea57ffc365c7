"""Typed stubs of the compiled core, ``damperlab._core`` (crates/damperlab-py)."""

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

class ParameterError(ValueError):
    """args: (message, path, value, unit, rule)."""

class SimulationError(RuntimeError): ...

class DamperModel:
    @property
    def kind(self) -> str: ...
    @property
    def n_states(self) -> int: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def outputs(self) -> list[tuple[str, str]]: ...
    @property
    def uses_control(self) -> bool: ...
    @property
    def control_channels(self) -> list[tuple[str, str, float, str]]: ...

def linear(
    c_rebound: float,
    c_compression: float,
    gas: tuple[float, float, float, float, float] | None = None,
    friction: tuple[float, float] | None = None,
    series_stiffness: float | None = None,
) -> DamperModel: ...
def lookup(
    rebound_velocity: Sequence[float],
    rebound_force: Sequence[float],
    compression_velocity: Sequence[float],
    compression_force: Sequence[float],
    interpolation: str = "monotone_cubic",
    extrapolation: str = "linear",
) -> DamperModel: ...
def quadrant(groups: Sequence[tuple[float, float, float, float]]) -> DamperModel: ...
def semi_active_linear(
    c_min: float, c_max: float, current_max: float, dead_time: float, time_constant: float
) -> DamperModel: ...
def adjustable(
    table_currents: list[float] | None = None,
    table_velocities: list[list[float]] | None = None,
    table_forces: list[list[float]] | None = None,
    middle_velocity: list[float] | None = None,
    middle_force: list[float] | None = None,
    k_rebound: tuple[float, float] | None = None,
    k_compression: tuple[float, float] | None = None,
    interpolation: str = "linear",
    extrapolation: str = "linear",
    hysteresis: tuple[float, float, float, float, float] | None = None,
    friction: tuple[float, float] = (0.0, 1e-3),
    response: list[tuple[float, float]] | None = None,
) -> DamperModel: ...
def bouc_wen(
    alpha_a: float,
    alpha_b: float,
    c0_a: float,
    c0_b: float,
    c1_a: float,
    c1_b: float,
    k0: float,
    k1: float,
    x0: float,
    gamma: float,
    beta: float,
    a: float,
    n: float,
    eta: float,
) -> DamperModel: ...
def simulate(
    model: DamperModel,
    t: npt.NDArray[np.float64],
    x: npt.NDArray[np.float64],
    v: npt.NDArray[np.float64],
    u: npt.NDArray[np.float64] | None = None,
    solver: str = "auto",
    rtol: float | None = None,
    atol: float | None = None,
    step: float | None = None,
    initial_state: Sequence[float] | None = None,
    start: int = 0,
    stop: int | None = None,
    max_steps: int | None = None,
    controls: Sequence[npt.NDArray[np.float64]] | None = None,
) -> dict[str, Any]: ...

# --- vehicle (crates/damperlab-py/src/vehicle.rs) ---------------------------------------

_Array = npt.NDArray[np.float64]

class RoadProfile:
    @staticmethod
    def iso8608(
        road_class: str | float,
        length: float,
        step: float,
        seed: int,
        band: tuple[float, float] = (0.011, 2.83),
        waviness: float = 2.0,
        coherence: str | float | None = None,
        track_width: float | None = None,
    ) -> RoadProfile: ...
    @staticmethod
    def from_arrays(x: _Array, z: _Array, z_right: _Array | None = None) -> RoadProfile: ...
    @staticmethod
    def flat(length: float, n_tracks: int = 1) -> RoadProfile: ...
    def with_obstacle(
        self, shape: str, x_start: float, length: float, height: float, track: int | None = None
    ) -> RoadProfile: ...
    @property
    def n_tracks(self) -> int: ...
    @property
    def x(self) -> _Array: ...
    def z(self, track: int = 0) -> _Array: ...
    def height(self, x: _Array, track: int = 0) -> _Array: ...

def iso8608_class(letter: str) -> tuple[float, float, float]: ...
def iso8608_psd(gd_n0: float, n: _Array, waviness: float = 2.0) -> _Array: ...
def road_coherence(
    coherence: str | float, n: _Array, track_width: float | None = None
) -> _Array: ...

class Vehicle:
    @staticmethod
    def quarter_car(
        m_s: float, m_u: float, k_s: float, k_t: float, damper: Any, c_t: float = 0.0
    ) -> Vehicle: ...
    @staticmethod
    def truck_8dof(
        params: dict[str, float] | None = None, dampers: dict[str, Any] | None = None
    ) -> Vehicle: ...
    @staticmethod
    def custom(name: str, dofs: Any, links: Any, dampers: Any, tyres: Any) -> Vehicle: ...
    def with_damper(self, name: str, damper: Any) -> Vehicle: ...
    @property
    def name(self) -> str: ...
    @property
    def dof_names(self) -> list[str]: ...
    @property
    def dof_kinds(self) -> list[str]: ...
    @property
    def damper_names(self) -> list[str]: ...
    @property
    def damper_kinds(self) -> list[str]: ...
    @property
    def link_names(self) -> list[str]: ...
    @property
    def tyre_names(self) -> list[str]: ...
    @property
    def wheelbase(self) -> float: ...
    def mass_matrix(self) -> _Array: ...
    def stiffness_matrix(self) -> _Array: ...
    def damping_matrix(self, c_equiv: dict[str, float] | None = None) -> _Array: ...
    def road_stiffness(self) -> _Array: ...
    def road_damping(self) -> _Array: ...
    def modes(self) -> list[dict[str, Any]]: ...
    def frequency_response(self, f: _Array, c_equiv: dict[str, float] | None = None) -> Any: ...

def ride_simulate(
    vehicle: Vehicle,
    t: _Array,
    road: RoadProfile | None = None,
    speed: float | None = None,
    x0: float | None = None,
    fade_in: float = 0.0,
    harmonic: Any = None,
    solver: str = "auto",
    step: float | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    max_steps: int | None = None,
    initial_state: Any = None,
) -> dict[str, Any]: ...
def twin_tube(damper: dict[str, Any]) -> DamperModel:
    """Twin-tube Advanced Damper Model (seed 000) from a dict mirroring the sheet section."""
    ...

def twin_tube_steady_force(damper: dict[str, Any], x: list[float], v: list[float]) -> list[float]:
    """Steady-flow (incompressible) force of the twin-tube at strokes x and velocities v, N."""
    ...

def hydropneumatic(
    piston_area: float,
    static_pressure: float,
    accumulator_1: tuple[float, float, float],
    accumulator_2: tuple[float, float, float],
    damper_1: tuple[list[float], list[float], list[float]],
    valve_3_loss_factor: float,
    valve_response: tuple[list[float], list[float]],
    damper_2: tuple[list[float], list[float], list[float]] | None = None,
    bypass_1_open: bool = True,
    bypass_2_open: bool = True,
    bulk_modulus: float = 1.5e9,
    vapour_pressure: float = 1e3,
    ambient_temperature: float = 293.15,
    atmospheric_pressure: float = 101325.0,
) -> DamperModel:
    """Seed 003 hydropneumatic twin-accumulator unit; accumulator = (gas_volume m^3,
    thermal_time_constant s, oil_volume m^3), damper = (flow m^3/s, drop closed Pa,
    drop open Pa), valve_response = (pressure drops Pa, response times s); u is
    valve 3's command (open when u > 0.5)."""
    ...

class ShimStackForce:
    """A shim stack solved by the force method (seed 004 §3.2); shims =
    [(outer_radius m, thickness m)], first against the piston first;
    backing = (radius m, clearance m)."""

    def __init__(
        self,
        clamp_radius: float,
        load_radius: float,
        preload: float,
        youngs_modulus: float,
        poisson_ratio: float,
        shims: list[tuple[float, float]],
        backing: tuple[float, float] | None = None,
    ) -> None: ...
    def solve(self, dp: float) -> dict[str, Any]:
        """dp_Pa, lift_m, flow_area_m2, tip_deflections_m, contact_forces_N,
        seat_force_N, max_stress_Pa, max_stress_shim (0-based), iterations."""
        ...
    def lift(self, dp: float) -> float: ...
    def lift_table(self, dp_max: float, points: int) -> tuple[list[float], list[float]]: ...
    def deflected_shape(
        self, dp: float, points: int = 41
    ) -> list[tuple[list[float], list[float]]]: ...
    @property
    def n_shims(self) -> int: ...
    @property
    def circumference(self) -> float: ...

def load_radius_from_port_area(a1: float, port_area: float) -> float:
    """Seed 004 Eq. 15: r0 = sqrt(a1^2 - A_s/pi), m."""
    ...

def monotube(damper: dict[str, Any]) -> DamperModel:
    """Seed 004 monotube damper from a dict mirroring the sheet's [damper] section."""
    ...

def needle_area(d: float, clicks: float, max_clicks: float) -> float:
    """Seed 004 Eq. 8: open needle-orifice area, m^2."""
    ...
