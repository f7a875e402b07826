"""
The dynamic level: the registered controllers (registry.hpp) and user controllers.
"""
from __future__ import annotations
import auvtrack._core
import auvtrack._core.trajectories
import numpy
import numpy.typing
import typing
__all__: list[str] = ['ComputedTorqueSE3', 'EulerAdaptive', 'EulerRise', 'HierarchicalAdaptive', 'HierarchicalRise', 'PidSE3', 'REGISTRY']
class HierarchicalAdaptive:
    """
    Controller 1+ (paper eqs. 12, 13, 20, 22, 27): the virtual velocity tracked by the
    model-free adaptive law with regressors (V_r', V, 1, e, |e||V| e_1).
    """
    GAINS: typing.ClassVar[tuple] = ('k1', 'k2', 'f', 'delta', 'theta0', 'feedforward', 'leakage', 'theta_max')
    KEY: typing.ClassVar[str] = '1+'
    def __getstate__(self) -> tuple:
        ...
    @typing.overload
    def __init__(self, k1: typing.SupportsFloat | typing.SupportsIndex = 4.0, k2: typing.SupportsFloat | typing.SupportsIndex = 1.4142135623730951, f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 1.0, delta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.1, theta0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, feedforward: str = 'paper', *, leakage: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, theta_max: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ...) -> None:
        """
        Parameters (the paper's values are the defaults)
        ----------
        k1, k2 : float
            Kinematic gains, > 0.
        f, delta : float or (5,)
            Adaptation rates and boundary layers, > 0.
        theta0 : float or (5,)
            Initial adaptive gains, >= 0.
        feedforward : {'paper', 'transported'}
        leakage : float or (N,)
            sigma-modification rates, 1/s, >= 0: theta' = f |e| |phi| - leakage (theta - theta0),
            which bounds theta by theta0 + sup(f |e| |phi|) / leakage. 0 (the default) is the paper's eq. (22).
        theta_max : float or (N,)
            Projection bound, theta <= theta_max, > 0 and >= theta0. +inf (the default) is the
            paper's eq. (22). See docs/robustness.md.
        """
    @typing.overload
    def __init__(self, *args: typing.Any, **kwargs: typing.Any) -> None:
        """
        Any other call: raises ValueError naming the unknown gain and listing the allowed.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def reset(self) -> None:
        """
        Restores theta to theta0.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, state: auvtrack._core.State, reference: auvtrack._core.trajectories.Reference, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The control input u (6,): body-frame force (N) and torque (N m) at time t.
        
        Parameters
        ----------
        t : float
            Time, s.
        state : State
            Measured state.
        reference : Reference
            Desired pose and velocities at t.
        dt : float
            Control period, s, > 0: the step over which the internal state is integrated.
        
        Returns
        -------
        ndarray, shape (6,)
        
        Raises
        ------
        ValueError
            On bad arguments (non-finite t, dt <= 0), or when the C++ step reports a fault: u not
            finite, the internal state would overflow, or (Euler baselines) the attitude is within
            sqrt(epsilon) of the pitch singularity. The internal state is then left unchanged.
        """
    @property
    def delta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        ...
    @property
    def f(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        ...
    @property
    def fault(self) -> str:
        """
        The fault of the last step ('none' when it succeeded).
        """
    @property
    def feedforward(self) -> str:
        ...
    @property
    def internal_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        The internal state as one vector (what simulate(record=('internal',)) records).
        """
    @property
    def k1(self) -> float:
        ...
    @property
    def k2(self) -> float:
        ...
    @property
    def leakage(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        sigma-modification rates (5,), 1/s (0: the paper's eq. 22).
        """
    @property
    def theta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        Adaptive gains theta_1..theta_5 (eq. 22).
        """
    @property
    def theta0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        ...
    @property
    def theta_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        Projection bounds on theta (5,) (+inf: the paper's eq. 22).
        """
    @property
    def virtual_velocity(self) -> auvtrack._core.VirtualVelocityOutput:
        """
        Kinematic-level output of the last step.
        """
class HierarchicalRise:
    """
    Controller 2+ (paper eqs. 12, 13, 28, 29): the virtual velocity tracked by a RISE law
    with the time-varying gain beta.
    """
    GAINS: typing.ClassVar[tuple] = ('k1', 'k2', 'k', 'beta0', 'feedforward')
    KEY: typing.ClassVar[str] = '2+'
    def __getstate__(self) -> tuple:
        ...
    @typing.overload
    def __init__(self, k1: typing.SupportsFloat | typing.SupportsIndex = 1.0, k2: typing.SupportsFloat | typing.SupportsIndex = 0.7071067811865476, k: typing.SupportsFloat | typing.SupportsIndex = 200.0, beta0: typing.SupportsFloat | typing.SupportsIndex = 20.0, feedforward: str = 'paper') -> None:
        """
        Parameters (the paper's values are the defaults)
        ----------
        k1, k2 : float
            Kinematic gains, > 0.
        k : float
            Feedback gain, > 1 (eq. 28).
        beta0 : float
            > 1 (eq. 29).
        feedforward : {'paper', 'transported'}
        """
    @typing.overload
    def __init__(self, *args: typing.Any, **kwargs: typing.Any) -> None:
        """
        Any other call: raises ValueError naming the unknown gain and listing the allowed.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def reset(self) -> None:
        """
        Clears the integrals; the next step captures e(0) again.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, state: auvtrack._core.State, reference: auvtrack._core.trajectories.Reference, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The control input u (6,): body-frame force (N) and torque (N m) at time t.
        
        Parameters
        ----------
        t : float
            Time, s.
        state : State
            Measured state.
        reference : Reference
            Desired pose and velocities at t.
        dt : float
            Control period, s, > 0: the step over which the internal state is integrated.
        
        Returns
        -------
        ndarray, shape (6,)
        
        Raises
        ------
        ValueError
            On bad arguments (non-finite t, dt <= 0), or when the C++ step reports a fault: u not
            finite, the internal state would overflow, or (Euler baselines) the attitude is within
            sqrt(epsilon) of the pitch singularity. The internal state is then left unchanged.
        """
    @property
    def beta(self) -> float:
        """
        beta of the last step (eq. 29).
        """
    @property
    def beta0(self) -> float:
        ...
    @property
    def e0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        e(0) = V_r - V at the first step after reset.
        """
    @property
    def fault(self) -> str:
        """
        The fault of the last step ('none' when it succeeded).
        """
    @property
    def feedforward(self) -> str:
        ...
    @property
    def integral(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        int (k e + beta Sgn(e)) dt (6,).
        """
    @property
    def internal_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[14, 1]"]:
        """
        The internal state as one vector (what simulate(record=('internal',)) records).
        """
    @property
    def k(self) -> float:
        ...
    @property
    def k1(self) -> float:
        ...
    @property
    def k2(self) -> float:
        ...
    @property
    def sign_integral(self) -> float:
        """
        int e^T Sgn(e) dt (eq. 29).
        """
    @property
    def virtual_velocity(self) -> auvtrack._core.VirtualVelocityOutput:
        """
        Kinematic-level output of the last step.
        """
class EulerAdaptive:
    """
    Controller 1, the Euler-angle adaptive baseline (after Zhao & Yuh 2005; see the docs for
    the reading used). Singular at pitch = +-90 deg by construction.
    """
    GAINS: typing.ClassVar[tuple] = ('sigma', 'f', 'delta', 'theta0', 'leakage', 'theta_max', 'regressors')
    KEY: typing.ClassVar[str] = '1'
    def __getstate__(self) -> tuple:
        ...
    @typing.overload
    def __init__(self, sigma: typing.SupportsFloat | typing.SupportsIndex = 1.0, f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 1.0, delta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.1, theta0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, *, leakage: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 0.0, theta_max: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., regressors: typing.SupportsInt | typing.SupportsIndex = 4) -> None:
        """
        Parameters (the paper's values are the defaults)
        ----------
        sigma : float
            Sliding-surface slope, > 0.
        f, delta : float or (4,)
            > 0.
        theta0 : float or (4,)
            >= 0.
        leakage : float or (N,)
            sigma-modification rates, 1/s, >= 0: theta' = f |e| |phi| - leakage (theta - theta0),
            which bounds theta by theta0 + sup(f |e| |phi|) / leakage. 0 (the default) is the paper's eq. (22).
        theta_max : float or (N,)
            Projection bound, theta <= theta_max, > 0 and >= theta0. +inf (the default) is the
            paper's eq. (22). See docs/robustness.md.
        regressors : int
            4 (default: phi = (eta_r'', eta', 1, s)) or 5 (adds |phi_5| = |s| |eta'|, the
            reading of the paper's i = 1..5; term 5 uses the gains of term 4).
        """
    @typing.overload
    def __init__(self, *args: typing.Any, **kwargs: typing.Any) -> None:
        """
        Any other call: raises ValueError naming the unknown gain and listing the allowed.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def reset(self) -> None:
        """
        Restores theta to theta0.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, state: auvtrack._core.State, reference: auvtrack._core.trajectories.Reference, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The control input u (6,): body-frame force (N) and torque (N m) at time t.
        
        Parameters
        ----------
        t : float
            Time, s.
        state : State
            Measured state.
        reference : Reference
            Desired pose and velocities at t.
        dt : float
            Control period, s, > 0: the step over which the internal state is integrated.
        
        Returns
        -------
        ndarray, shape (6,)
        
        Raises
        ------
        ValueError
            On bad arguments (non-finite t, dt <= 0), or when the C++ step reports a fault: u not
            finite, the internal state would overflow, or (Euler baselines) the attitude is within
            sqrt(epsilon) of the pitch singularity. The internal state is then left unchanged.
        """
    @property
    def delta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        ...
    @property
    def f(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        ...
    @property
    def fault(self) -> str:
        """
        The fault of the last step ('none' when it succeeded).
        """
    @property
    def internal_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        The internal state as one vector (what simulate(record=('internal',)) records).
        """
    @property
    def leakage(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        sigma-modification rates (4,), 1/s (0: the paper's eq. 22).
        """
    @property
    def regressors(self) -> int:
        """
        4 or 5.
        """
    @property
    def sigma(self) -> float:
        ...
    @property
    def theta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        Adaptive gains theta_1..theta_4.
        """
    @property
    def theta0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        ...
    @property
    def theta5(self) -> float:
        """
        Adaptive gain theta_5 (regressors = 5).
        """
    @property
    def theta_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        Projection bounds on theta (4,) (+inf: the paper's eq. 22).
        """
class EulerRise:
    """
    Controller 2, the Euler-angle RISE baseline (Fischer et al., IEEE T-RO 2014) with a constant
    beta. Singular at pitch = +-90 deg by construction.
    """
    GAINS: typing.ClassVar[tuple] = ('alpha1', 'alpha2', 'ks', 'beta')
    KEY: typing.ClassVar[str] = '2'
    def __getstate__(self) -> tuple:
        ...
    @typing.overload
    def __init__(self, alpha1: typing.SupportsFloat | typing.SupportsIndex = 1.0, alpha2: typing.SupportsFloat | typing.SupportsIndex = 1.0, ks: typing.SupportsFloat | typing.SupportsIndex = 200.0, beta: typing.SupportsFloat | typing.SupportsIndex = 20.0) -> None:
        """
        Parameters (the paper's values are the defaults)
        ----------
        alpha1, alpha2 : float
            > 0.
        ks : float
            > 0.
        beta : float
            >= 0.
        """
    @typing.overload
    def __init__(self, *args: typing.Any, **kwargs: typing.Any) -> None:
        """
        Any other call: raises ValueError naming the unknown gain and listing the allowed.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def reset(self) -> None:
        """
        Clears the integral; the next step captures e2(0) again.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, state: auvtrack._core.State, reference: auvtrack._core.trajectories.Reference, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The control input u (6,): body-frame force (N) and torque (N m) at time t.
        
        Parameters
        ----------
        t : float
            Time, s.
        state : State
            Measured state.
        reference : Reference
            Desired pose and velocities at t.
        dt : float
            Control period, s, > 0: the step over which the internal state is integrated.
        
        Returns
        -------
        ndarray, shape (6,)
        
        Raises
        ------
        ValueError
            On bad arguments (non-finite t, dt <= 0), or when the C++ step reports a fault: u not
            finite, the internal state would overflow, or (Euler baselines) the attitude is within
            sqrt(epsilon) of the pitch singularity. The internal state is then left unchanged.
        """
    @property
    def alpha1(self) -> float:
        ...
    @property
    def alpha2(self) -> float:
        ...
    @property
    def beta(self) -> float:
        ...
    @property
    def e2_0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        e2(0), captured at the first step after reset.
        """
    @property
    def fault(self) -> str:
        """
        The fault of the last step ('none' when it succeeded).
        """
    @property
    def integral(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        int [(ks + 1) alpha2 e2 + beta Sgn(e2)] dt (6,).
        """
    @property
    def internal_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 1]"]:
        """
        The internal state as one vector (what simulate(record=('internal',)) records).
        """
    @property
    def ks(self) -> float:
        ...
class PidSE3:
    """
    PidSE3, a model-free PID baseline on the body-frame SE(3) error (quaternion attitude
    error), with integral clamping, conditional integration and per-axis output limits
    (docs/controllers-baselines.md).
    """
    GAINS: typing.ClassVar[tuple] = ('kp', 'ki', 'kd', 'integral_limit', 'output_limit')
    KEY: typing.ClassVar[str] = 'pid'
    def __getstate__(self) -> tuple:
        ...
    @typing.overload
    def __init__(self, kp: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., ki: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., kd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., integral_limit: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., output_limit: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ...) -> None:
        """
        Parameters (each a float or (6,): force axes then torque axes)
        ----------
        kp, ki, kd : proportional, integral and derivative gains, >= 0.
        integral_limit : bound of the integral (N, N m), > 0 (+inf: none).
        output_limit : bound of |u_i|, > 0 (+inf: none).
        """
    @typing.overload
    def __init__(self, *args: typing.Any, **kwargs: typing.Any) -> None:
        """
        Any other call: raises ValueError naming the unknown gain and listing the allowed.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def reset(self) -> None:
        """
        Zeroes the integral.
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, state: auvtrack._core.State, reference: auvtrack._core.trajectories.Reference, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The control input u (6,): body-frame force (N) and torque (N m) at time t.
        
        Parameters
        ----------
        t : float
            Time, s.
        state : State
            Measured state.
        reference : Reference
            Desired pose and velocities at t.
        dt : float
            Control period, s, > 0: the step over which the internal state is integrated.
        
        Returns
        -------
        ndarray, shape (6,)
        
        Raises
        ------
        ValueError
            On bad arguments (non-finite t, dt <= 0), or when the C++ step reports a fault: u not
            finite, the internal state would overflow, or (Euler baselines) the attitude is within
            sqrt(epsilon) of the pitch singularity. The internal state is then left unchanged.
        """
    @property
    def fault(self) -> str:
        """
        The fault of the last step ('none' when it succeeded).
        """
    @property
    def integral(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The integral I (6,), N and N m.
        """
    @property
    def integral_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def internal_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The internal state as one vector (what simulate(record=('internal',)) records).
        """
    @property
    def kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def ki(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def output_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def pose_error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        (e_p, e_R) of the last step (6,).
        """
    @property
    def velocity_error(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        e_v of the last step (6,).
        """
class ComputedTorqueSE3:
    """
    ComputedTorqueSE3, a Slotine-Li computed-torque baseline on the paper's virtual velocity
    with its own (optionally scaled) vehicle model (docs/controllers-baselines.md).
    """
    GAINS: typing.ClassVar[tuple] = ('k1', 'k2', 'k', 'feedforward', 'vehicle', 'model_scaling')
    KEY: typing.ClassVar[str] = 'computed_torque'
    def __getstate__(self) -> tuple:
        ...
    @typing.overload
    def __init__(self, k1: typing.SupportsFloat | typing.SupportsIndex = 4.0, k2: typing.SupportsFloat | typing.SupportsIndex = 1.4142135623730951, k: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = 200.0, feedforward: str = 'paper', vehicle: typing.Any = None, model_scaling: typing.Any = None) -> None:
        """
        Parameters
        ----------
        k1, k2 : float
            Kinematic gains, > 0 (eqs. 12, 13).
        k : float or (6,)
            Feedback gain on e = V_r - V, > 0.
        feedforward : {'paper', 'transported'}
        vehicle : Vehicle, optional
            The controller's model (the ODIN surrogate if omitted).
        model_scaling : ParameterScaling, optional
            Mismatch applied to the model.
        """
    @typing.overload
    def __init__(self, *args: typing.Any, **kwargs: typing.Any) -> None:
        """
        Any other call: raises ValueError naming the unknown gain and listing the allowed.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def reset(self) -> None:
        """
        Clears the diagnostics (the law has no state).
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, state: auvtrack._core.State, reference: auvtrack._core.trajectories.Reference, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The control input u (6,): body-frame force (N) and torque (N m) at time t.
        
        Parameters
        ----------
        t : float
            Time, s.
        state : State
            Measured state.
        reference : Reference
            Desired pose and velocities at t.
        dt : float
            Control period, s, > 0: the step over which the internal state is integrated.
        
        Returns
        -------
        ndarray, shape (6,)
        
        Raises
        ------
        ValueError
            On bad arguments (non-finite t, dt <= 0), or when the C++ step reports a fault: u not
            finite, the internal state would overflow, or (Euler baselines) the attitude is within
            sqrt(epsilon) of the pitch singularity. The internal state is then left unchanged.
        """
    @property
    def fault(self) -> str:
        """
        The fault of the last step ('none' when it succeeded).
        """
    @property
    def feedforward(self) -> str:
        ...
    @property
    def internal_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[0, 1]"]:
        """
        The internal state as one vector (what simulate(record=('internal',)) records).
        """
    @property
    def k(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def k1(self) -> float:
        ...
    @property
    def k2(self) -> float:
        ...
    @property
    def virtual_velocity(self) -> auvtrack._core.VirtualVelocityOutput:
        """
        Kinematic-level output of the last step.
        """
class _UserController:
    """
    A user controller as the C++ loops run it (use auvtrack.controllers.Controller or
    auvtrack.controllers.CFunction rather than this class).
    """
    @staticmethod
    def from_address(address: typing.SupportsInt | typing.SupportsIndex, state_size: typing.SupportsInt | typing.SupportsIndex = 0, initial_state: typing.Any = None, user_data: typing.SupportsInt | typing.SupportsIndex = 0, keep_alive: typing.Any = None) -> _UserController:
        """
        A C-ABI controller from its function's address (auvtrack/c_abi.h).
        """
    @staticmethod
    def from_python(obj: typing.Any) -> _UserController:
        """
        A Python controller: obj.step(t, state, reference, dt) -> u, obj.reset().
        """
    def __reduce_ex__(self, arg0: typing.Any) -> typing.Any:
        ...
    def reset(self) -> None:
        """
        Restores the initial state (and calls the Python controller's reset()).
        """
    def step(self, t: typing.SupportsFloat | typing.SupportsIndex, state: auvtrack._core.State, reference: auvtrack._core.trajectories.Reference, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The control input u (6,): body-frame force (N) and torque (N m) at time t.
        
        Parameters
        ----------
        t : float
            Time, s.
        state : State
            Measured state.
        reference : Reference
            Desired pose and velocities at t.
        dt : float
            Control period, s, > 0: the step over which the internal state is integrated.
        
        Returns
        -------
        ndarray, shape (6,)
        
        Raises
        ------
        ValueError
            On bad arguments (non-finite t, dt <= 0), or when the C++ step reports a fault: u not
            finite, the internal state would overflow, or (Euler baselines) the attitude is within
            sqrt(epsilon) of the pitch singularity. The internal state is then left unchanged.
        """
    @property
    def fault(self) -> str:
        """
        The fault of the last step ('none' when it succeeded).
        """
    @property
    def internal_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The state buffer (state_size,).
        """
REGISTRY: tuple = (('1+', 'HierarchicalAdaptive'), ('2+', 'HierarchicalRise'), ('1', 'EulerAdaptive'), ('2', 'EulerRise'), ('pid', 'PidSE3'), ('computed_torque', 'ComputedTorqueSE3'))
