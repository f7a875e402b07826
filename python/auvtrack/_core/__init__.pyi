"""
auvtrack's compiled core: SO(3), vehicle dynamics, RK4, trajectories, controllers.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
from . import so3
from . import trajectories
from . import controllers
from . import thrusters
from . import scenario
__all__: list[str] = ['CancelToken', 'Pose', 'RunCancelled', 'State', 'Vehicle', 'VirtualVelocity', 'VirtualVelocityOutput', 'controllers', 'rk4_step', 'scenario', 'so3', 'thrusters', 'trajectories']
class CancelToken:
    """
    A thread-safe cancellation flag. Pass it as cancel= to a run; cancel() (from any thread)
    stops the run at its next poll (every 64 integration steps) and the run raises
    RunCancelled. A token stays cancelled: use a new one for the next run.
    """
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def cancel(self) -> None:
        """
        Asks every run given this token to stop (thread-safe, idempotent).
        """
    @property
    def cancelled(self) -> bool:
        """
        Whether cancel() has been called.
        """
class RunCancelled(RuntimeError):
    """
    Raised by a run stopped because its CancelToken was cancelled (a RuntimeError).
    """
class Pose:
    """
    A rigid-body pose (R, p) in SE(3): x_world = R x_body + p.
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> None:
        """
        Parameters
        ----------
        R : array_like (3, 3), optional
            Rotation body -> world (identity if omitted).
        p : array_like (3,), optional
            Position in the world frame, m (zero if omitted).
        """
    def __matmul__(self, other: Pose) -> Pose:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def act(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Maps a point from body to world coordinates: R x + p.
        """
    def compose(self, other: Pose) -> Pose:
        """
        self * other = (R1 R2, R1 p2 + p1).
        """
    def inverse(self) -> Pose:
        """
        The inverse pose (R^T, -R^T p).
        """
    @property
    def R(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        Rotation body -> world, (3, 3).
        """
    @property
    def p(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Position of the body origin in the world frame, m, (3,).
        """
class Vehicle:
    """
    The 6-DOF vehicle model of paper eq. (3):
    M V' + C(V) V + D(V) V + G(R) + d = u (body frame, SI units).
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, M: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], D_linear: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], D_quadratic: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], W: typing.SupportsFloat | typing.SupportsIndex, B: typing.SupportsFloat | typing.SupportsIndex, r_g: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], r_b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        Parameters
        ----------
        M : array_like (6, 6)
            Inertia including added mass, symmetric positive definite.
        D_linear : array_like (6,) or (6, 6)
            Linear damping (a diagonal or a full dissipative matrix).
        D_quadratic : array_like (6,)
            Quadratic damping coefficients, >= 0.
        W, B : float
            Weight and buoyancy, N, >= 0.
        r_g, r_b : array_like (3,)
            Centres of gravity and buoyancy in the body frame, m.
        
        Raises
        ------
        ValueError
            When a value is not finite, has the wrong shape, M is not SPD or the damping is negative.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def acceleration(self, R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], V: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], d: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        V' = M^-1 (u - C(V) V - D(V) V - G(R) - d), paper eq. (3).
        
        Parameters
        ----------
        R : (3, 3) rotation body -> world
        V : (6,) body velocity (v, w)
        u : (6,) body-frame force and torque
        d : (6,), optional
            Disturbance wrench (zero if omitted).
        
        Returns
        -------
        ndarray, shape (6,)
        """
    def coriolis(self, V: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        C(V) (6, 6), Fossen's m2c construction from M; skew-symmetric.
        """
    def damping(self, V: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        D(V) = D_l + diag(D_q) diag(|V|) (6, 6); the damping force is D(V) @ V.
        """
    def restoring(self, R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        G(R) (6,): restoring force and moment of gravity and buoyancy (no Euler angles).
        """
    @property
    def B(self) -> float:
        """
        Buoyancy, N.
        """
    @property
    def D_linear(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        Linear damping matrix (6, 6).
        """
    @property
    def D_quadratic(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Quadratic damping coefficients (6,).
        """
    @property
    def M(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        Inertia matrix M (6, 6).
        """
    @property
    def W(self) -> float:
        """
        Weight, N.
        """
    @property
    def r_b(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Centre of buoyancy (body frame), m.
        """
    @property
    def r_g(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Centre of gravity (body frame), m.
        """
class State:
    """
    Vehicle state: pose (R, p) and body velocity V = (v, w).
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, V: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> None:
        """
        Parameters
        ----------
        R : array_like (3, 3), optional
            Rotation body -> world (identity if omitted);
            projected onto SO(3) when within auvtrack.so3.ROTATION_TOLERANCE, rejected otherwise.
        p : array_like (3,), optional
            Position in the world (NED) frame, m (zero if omitted).
        V : array_like (6,), optional
            Body velocity (v, w), m/s and rad/s (zero if omitted).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def R(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        Rotation body -> world (3, 3).
        """
    @R.setter
    def R(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def V(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Body velocity (6,).
        """
    @V.setter
    def V(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def p(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Position, m (3,).
        """
    @p.setter
    def p(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
class VirtualVelocityOutput:
    """
    Output of the kinematic level.
    """
    @property
    def V_r(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Virtual velocity (v_r, w_r), eqs. (12), (13).
        """
    @property
    def V_r_dot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Its time derivative.
        """
    @property
    def position_error(self) -> float:
        """
        |p - p_d|, m.
        """
    @property
    def rotation_error(self) -> float:
        """
        Angle of R_d^T R, rad.
        """
class VirtualVelocity:
    """
    The kinematic level (paper Section 3): the bounded, smooth virtual velocity V_r of eq. (12)
    and the sign-corrected eq. (13), w_r = -(2 k2 / sqrt(1 + cos dtheta)) vee(E - E^T) + w_ff,
    with its analytic time derivative.
    """
    def __init__(self, k1: typing.SupportsFloat | typing.SupportsIndex, k2: typing.SupportsFloat | typing.SupportsIndex, feedforward: str = 'paper') -> None:
        """
        Parameters
        ----------
        k1 : float
            > 0, m/s: bound of the corrective linear velocity (eq. 12).
        k2 : float
            > 0, 1/s: attitude gain (eq. 13).
        feedforward : {'paper', 'transported'}
            w_ff = w_d as printed, or R^T R_d w_d.
        """
    def evaluate(self, state: State, reference: trajectories.Reference) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]]:
        """
        (V_r, V_r_dot), each (6,). V_r_dot uses the measured velocity and the reference's
        derivatives only, never the vehicle's acceleration.
        """
    @property
    def feedforward(self) -> str:
        ...
    @property
    def k1(self) -> float:
        ...
    @property
    def k2(self) -> float:
        ...
def _lane_candidate(vehicle: Vehicle, controller: typing.Any, trajectory: typing.Any, initial: State) -> bool:
    """
    Whether _simulate_batch can put this run in SIMD lanes (Controller 1+ or 2+ of
    auvtrack.controllers on a built-in trajectory).
    """
def _resolve_simd(simd: typing.Any) -> str:
    """
    The lane path _simulate_batch takes for simd (None: AUVTRACK_SIMD, 'scalar' when it is
    unset; 'auto': the widest this CPU supports); ValueError as there.
    """
def _simd_paths() -> tuple:
    """
    The SIMD paths of simulate_batch that this build and CPU support, widest first (the
    first is what simd='auto' picks); 'scalar' is always last.
    """
@typing.overload
def _simulate(vehicle: Vehicle, controller: controllers.HierarchicalAdaptive, trajectory: typing.Any, initial: State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level closed-loop run; use auvtrack.simulate, which validates and wraps the result.
    fields: None (every quantity) or the names of those to record (t always).
    Ctrl-C stops it within about 10 ms and raises KeyboardInterrupt; cancel (a CancelToken)
    stops it when cancelled and raises RunCancelled. Runs on a copy of the controller, written
    back at the end; the controller is refused to other callers (RuntimeError) meanwhile.
    """
@typing.overload
def _simulate(vehicle: Vehicle, controller: controllers.HierarchicalRise, trajectory: typing.Any, initial: State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level closed-loop run; use auvtrack.simulate, which validates and wraps the result.
    fields: None (every quantity) or the names of those to record (t always).
    Ctrl-C stops it within about 10 ms and raises KeyboardInterrupt; cancel (a CancelToken)
    stops it when cancelled and raises RunCancelled. Runs on a copy of the controller, written
    back at the end; the controller is refused to other callers (RuntimeError) meanwhile.
    """
@typing.overload
def _simulate(vehicle: Vehicle, controller: controllers.EulerAdaptive, trajectory: typing.Any, initial: State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level closed-loop run; use auvtrack.simulate, which validates and wraps the result.
    fields: None (every quantity) or the names of those to record (t always).
    Ctrl-C stops it within about 10 ms and raises KeyboardInterrupt; cancel (a CancelToken)
    stops it when cancelled and raises RunCancelled. Runs on a copy of the controller, written
    back at the end; the controller is refused to other callers (RuntimeError) meanwhile.
    """
@typing.overload
def _simulate(vehicle: Vehicle, controller: controllers.EulerRise, trajectory: typing.Any, initial: State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level closed-loop run; use auvtrack.simulate, which validates and wraps the result.
    fields: None (every quantity) or the names of those to record (t always).
    Ctrl-C stops it within about 10 ms and raises KeyboardInterrupt; cancel (a CancelToken)
    stops it when cancelled and raises RunCancelled. Runs on a copy of the controller, written
    back at the end; the controller is refused to other callers (RuntimeError) meanwhile.
    """
@typing.overload
def _simulate(vehicle: Vehicle, controller: controllers.PidSE3, trajectory: typing.Any, initial: State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level closed-loop run; use auvtrack.simulate, which validates and wraps the result.
    fields: None (every quantity) or the names of those to record (t always).
    Ctrl-C stops it within about 10 ms and raises KeyboardInterrupt; cancel (a CancelToken)
    stops it when cancelled and raises RunCancelled. Runs on a copy of the controller, written
    back at the end; the controller is refused to other callers (RuntimeError) meanwhile.
    """
@typing.overload
def _simulate(vehicle: Vehicle, controller: controllers.ComputedTorqueSE3, trajectory: typing.Any, initial: State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level closed-loop run; use auvtrack.simulate, which validates and wraps the result.
    fields: None (every quantity) or the names of those to record (t always).
    Ctrl-C stops it within about 10 ms and raises KeyboardInterrupt; cancel (a CancelToken)
    stops it when cancelled and raises RunCancelled. Runs on a copy of the controller, written
    back at the end; the controller is refused to other callers (RuntimeError) meanwhile.
    """
@typing.overload
def _simulate(vehicle: Vehicle, controller: controllers._UserController, trajectory: typing.Any, initial: State, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, record: collections.abc.Sequence[str] = [], *, fields: typing.Any = None, cancel: typing.Any = None) -> dict:
    """
    Low-level closed-loop run; use auvtrack.simulate, which validates and wraps the result.
    fields: None (every quantity) or the names of those to record (t always).
    Ctrl-C stops it within about 10 ms and raises KeyboardInterrupt; cancel (a CancelToken)
    stops it when cancelled and raises RunCancelled. Runs on a copy of the controller, written
    back at the end; the controller is refused to other callers (RuntimeError) meanwhile.
    """
def _simulate_batch(vehicles: list, controllers: list, trajectories: list, initials: list, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, control_every: typing.SupportsIndex, record_every: typing.SupportsIndex, threads: typing.SupportsIndex, *, cancel: typing.Any = None, simd: typing.Any = None, fields: typing.Any = None, all_in_lanes: bool = False) -> dict:
    """
    Low-level batch of independent closed-loop runs on C++ threads (GIL released); use
    auvtrack.simulate_batch, which validates, broadcasts and wraps the result. The calling
    thread waits in 10 ms slices: Ctrl-C stops every run and raises KeyboardInterrupt,
    cancel (a CancelToken) stops them and raises RunCancelled. Each run uses its own copy
    of its controller. Runs of Controller 1+ or 2+ on a built-in trajectory go in SIMD
    lanes when asked for: simd='auto' (the widest path the CPU supports) or a path name
    ('sse2', 'avx2', 'avx512'; 'scalar': none); simd=None reads AUVTRACK_SIMD, 'scalar'
    when it is unset. fields: None (every quantity) or the names of those to record (t
    always). all_in_lanes: every run in lanes, a group of fewer runs than half the width
    too (ValueError for a run that cannot be). The result's peak_input is each lane run's
    largest |u_i| over its applied commands (NaN for a run on the scalar path).
    """
def rk4_step(vehicle: Vehicle, state: State, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], dt: typing.SupportsFloat | typing.SupportsIndex, d: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> State:
    """
    One RK4 step of eqs. (1) and (3) with u (and d) held over the step; R stays in SO(3)
    (the attitude is integrated as a unit quaternion). Fourth order in dt.
    
    Parameters
    ----------
    vehicle : Vehicle
    state : State
    u : (6,) body-frame wrench
    dt : float
        Step, s, > 0.
    d : (6,), optional
        Disturbance wrench.
    
    Returns
    -------
    State
    
    Raises
    ------
    ValueError
        On bad arguments, or when the step overflows to a non-finite state.
    """
_SAMPLE_FIELDS: tuple = (('t', 1), ('p', 3), ('R', 9), ('V', 6), ('u', 6), ('p_d', 3), ('R_d', 9), ('position_error', 1), ('rotation_error', 1))
__version__: str = '0.1.0'
