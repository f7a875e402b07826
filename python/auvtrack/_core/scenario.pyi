"""
Disturbance models (disturbances.hpp) and the scenario loop (scenario_loop.hpp).
"""
from __future__ import annotations
import auvtrack._core
import auvtrack._core.controllers
import auvtrack._core.thrusters
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Current', 'ParameterScaling', 'SensorNoise', 'WrenchDisturbance']
class Current:
    """
    An ocean current in the world (NED) frame, m/s: constant (sigma = 0) or a first-order
    Gauss-Markov process about `mean` with stationary standard deviation sigma and
    correlation time time_constant. It enters the plant through the relative velocity
    nu_r = V - (R^T v_c, 0) (Fossen's model for an irrotational current).
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, mean: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = (0.0, 0.0, 0.0), sigma: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, time_constant: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Parameters
        ----------
        mean : (3,)
            World-frame current, m/s.
        sigma : float or (3,)
            Stationary standard deviation per axis, m/s, >= 0.
        time_constant : float
            Correlation time, s, > 0 when sigma > 0.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def mean(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def sigma(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def time_constant(self) -> float:
        ...
class WrenchDisturbance:
    """
    The disturbance wrench d of eq. (3) (M V' + C V + D V + G + d = u), body frame, per
    component: d_i(t) = constant_i + amplitude_i sin(frequency_i t + phase_i) + x_i(t), x a
    zero-mean Gauss-Markov process (sigma_i, time_constant).
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, constant: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, amplitude: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, frequency: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, phase: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, sigma: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, time_constant: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Parameters (each a float or (6,); N for forces, N m for torques)
        ----------
        constant, amplitude : d's constant part and sinusoid amplitudes.
        frequency, phase : rad/s and rad.
        sigma : stationary standard deviation of the random part, >= 0.
        time_constant : float
            s, > 0 when sigma > 0.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def deterministic(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        constant + amplitude sin(frequency t + phase) (6,).
        """
    @property
    def amplitude(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def constant(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def frequency(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def phase(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def sigma(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def time_constant(self) -> float:
        ...
class SensorNoise:
    """
    White Gaussian noise on what the controller measures: p + n_p, R exp(n_R), v + n_v,
    w + n_w (standard deviations in m, rad, m/s, rad/s).
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, position: typing.SupportsFloat | typing.SupportsIndex = 0.0, attitude: typing.SupportsFloat | typing.SupportsIndex = 0.0, linear_velocity: typing.SupportsFloat | typing.SupportsIndex = 0.0, angular_velocity: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def angular_velocity(self) -> float:
        ...
    @property
    def attitude(self) -> float:
        ...
    @property
    def linear_velocity(self) -> float:
        ...
    @property
    def position(self) -> float:
        ...
class ParameterScaling:
    """
    Model mismatch: M' = S_M M S_M, D_l' = S_D D_l S_D with S = diag(sqrt(factor)), so
    diagonal entries are multiplied by the factors; D_q' = factor .* D_q; W' = weight W,
    B' = buoyancy B. All factors > 0.
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, inertia: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 1.0, damping_linear: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 1.0, damping_quadratic: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 1.0, weight: typing.SupportsFloat | typing.SupportsIndex = 1.0, buoyancy: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def apply(self, vehicle: auvtrack._core.Vehicle) -> auvtrack._core.Vehicle:
        """
        The plant: a new Vehicle with the scaled parameters.
        """
    @property
    def buoyancy(self) -> float:
        ...
    @property
    def damping_linear(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def damping_quadratic(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def inertia(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def weight(self) -> float:
        ...
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.HierarchicalAdaptive, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters6, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.HierarchicalAdaptive, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters8, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.HierarchicalRise, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters6, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.HierarchicalRise, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters8, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.EulerAdaptive, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters6, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.EulerAdaptive, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters8, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.EulerRise, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters6, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.EulerRise, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters8, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.PidSE3, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters6, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.PidSE3, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters8, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.ComputedTorqueSE3, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters6, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers.ComputedTorqueSE3, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters8, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers._UserController, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters6, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
@typing.overload
def _run_scenario(vehicle: auvtrack._core.Vehicle, controller: auvtrack._core.controllers._UserController, trajectory: typing.Any, thrusters: auvtrack._core.thrusters.Thrusters8, initial: auvtrack._core.State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, current: Current, wrench: WrenchDisturbance, noise: SensorNoise, seed: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.
    """
def _undisturbed(current: Current, wrench: WrenchDisturbance, noise: SensorNoise) -> bool:
    """
    Whether these conditions leave the closed loop as simulate() runs it: no current, no
    disturbance wrench and no sensor noise (ScenarioConditions::undisturbed()).
    """
_ARRAYS: tuple = ('t', 'p', 'R', 'V', 'measured_p', 'measured_V', 'p_d', 'R_d', 'u_command', 'u_applied', 'f_command', 'f_applied', 'limited', 'current', 'disturbance', 'position_error', 'rotation_error')
