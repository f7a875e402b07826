"""
Desired trajectories g_d(t) (paper eqs. 48, 49).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Helix', 'PitchLoop', 'REGISTRY', 'Reference', 'SampledTrajectory', 'Trajectory', 'Waypoints']
class Reference:
    """
    The desired pose and body-frame velocities at one instant.
    
    R, p: desired pose; v = R^T p', w with R' = R hat(w) (desired body frame);
    v_dot, w_dot: their time derivatives.
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, w: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, v_dot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, w_dot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> None:
        """
        Parameters
        ----------
        R : (3, 3) desired rotation
        p : (3,) desired position, m
        v, w : (3,), optional
            Desired body-frame linear (m/s) and angular (rad/s) velocity (zero if omitted).
        v_dot, w_dot : (3,), optional
            Their time derivatives (zero if omitted).
        
        Raises
        ------
        ValueError
            When a value is not finite, has the wrong shape or dtype, or R is not a rotation
            (within auvtrack.so3.ROTATION_TOLERANCE, R is projected onto SO(3)).
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def R(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        Desired rotation R_d (3, 3).
        """
    @property
    def p(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Desired position p_d, m (3,).
        """
    @property
    def v(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        v_d = R_d^T p_d', m/s (3,).
        """
    @property
    def v_dot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        dv_d/dt, m/s^2 (3,).
        """
    @property
    def w(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        w_d with R_d' = R_d hat(w_d), rad/s (3,).
        """
    @property
    def w_dot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        dw_d/dt, rad/s^2 (3,).
        """
class Trajectory:
    """
    Base class of desired trajectories. Subclass it in Python and override at(t) -> Reference;
    call super().__init__() in your __init__. Simulations with a Python trajectory call back
    into Python at every step (slower than the built-in C++ trajectories).
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self) -> None:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def at(self, t: typing.SupportsFloat | typing.SupportsIndex) -> Reference:
        """
        The reference at time t (s), finite. Raises ValueError for a non-finite t or reference.
        """
class _PythonTrajectory(Trajectory):
    """
    The handle that runs a Python trajectory's at() inside the C++ loops (taking the GIL for
    each call). auvtrack.simulate and simulate_batch make it; users never need to.
    """
    def __init__(self, trajectory: typing.Any) -> None:
        ...
    @property
    def trajectory(self) -> typing.Any:
        ...
class Helix(Trajectory):
    """
    The paper's first trajectory (eq. 48): R_d = R_z(-rate t),
    p_d = (radius sin(rate t), radius cos(rate t), climb t).
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, radius: typing.SupportsFloat | typing.SupportsIndex = 2.0, rate: typing.SupportsFloat | typing.SupportsIndex = 0.1, climb: typing.SupportsFloat | typing.SupportsIndex = 0.05) -> None:
        """
        Parameters
        ----------
        radius : float
            m, > 0.
        rate : float
            rad/s.
        climb : float
            m/s (positive is down, NED).
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def at(self, t: typing.SupportsFloat | typing.SupportsIndex) -> Reference:
        """
        The reference at time t (s). Raises ValueError for a non-finite t, or a t so large that
        the reference overflows.
        """
    @property
    def climb(self) -> float:
        ...
    @property
    def radius(self) -> float:
        ...
    @property
    def rate(self) -> float:
        ...
class PitchLoop(Trajectory):
    """
    The paper's second trajectory (eq. 49): R_d = R_y(-rate t), p_d = (0, 0, climb t).
    The pitch passes -90 deg at t = pi / (2 rate) (5 pi s by default).
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, rate: typing.SupportsFloat | typing.SupportsIndex = 0.1, climb: typing.SupportsFloat | typing.SupportsIndex = 0.05) -> None:
        """
        Parameters
        ----------
        rate : float
            rad/s.
        climb : float
            m/s (positive is down, NED).
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def at(self, t: typing.SupportsFloat | typing.SupportsIndex) -> Reference:
        """
        The reference at time t (s). Raises ValueError for a non-finite t, or a t so large that
        the reference overflows.
        """
    @property
    def climb(self) -> float:
        ...
    @property
    def rate(self) -> float:
        ...
class Waypoints(Trajectory):
    """
    Timed pose waypoints (t_i, p_i, R_i) joined by minimum-jerk segments: on each segment
    s = 10 tau^3 - 15 tau^4 + 6 tau^5, p_d = p_i + s (p_{i+1} - p_i), R_d = R_i exp(s log(R_i^T R_{i+1})),
    with analytic body-frame velocities and accelerations. The reference comes to rest at every
    waypoint (C2), holds the first pose before t_0 and the last after t_{n-1}. At most 64 waypoints.
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], rotations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> None:
        """
        Parameters
        ----------
        times : (n,)
            s, strictly increasing, 1 <= n <= 64.
        positions : (n, 3)
            World (NED) positions, m.
        rotations : (n, 3, 3), optional
            Body -> world rotations (identity if omitted).
        
        Raises
        ------
        ValueError
            Naming the waypoint, for non-increasing times, non-finite values or a non-rotation.
        """
    def __len__(self) -> int:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def at(self, t: typing.SupportsFloat | typing.SupportsIndex) -> Reference:
        """
        The reference at time t (s); t must be finite (ValueError naming t otherwise).
        """
    def rotation(self, i: typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        Rotation of waypoint i (3, 3).
        """
    @property
    def positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        Waypoint positions, m (n, 3).
        """
    @property
    def times(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Waypoint times, s (n,).
        """
class SampledTrajectory(Trajectory):
    """
    Timed pose samples (t_i, p_i, q_i) interpolated by clamped cubic splines in position and
    in the normalised quaternion components (C2, O(h^4)), with analytic body-frame velocities
    and accelerations; holds the end poses outside [t_0, t_{n-1}]. At most 1024 samples
    (docs/controllers-baselines.md).
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], quaternions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], start_velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, end_velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> None:
        """
        Parameters
        ----------
        times : (n,)
            s, strictly increasing, n >= 2.
        positions : (n, 3)
            World (NED) positions, m.
        quaternions : (n, 4)
            Body -> world attitudes, x-y-z-w, unit to 1e-6 (q and -q are the same sample).
        start_velocity, end_velocity : (6,), optional
            Body velocities (v, w) that clamp the splines at the ends (zero if omitted).
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def at(self, t: typing.SupportsFloat | typing.SupportsIndex) -> Reference:
        """
        The reference at time t.
        """
REGISTRY: tuple = (('helix', 'Helix'), ('pitch_loop', 'PitchLoop'), ('waypoints', 'Waypoints'), ('sampled', 'SampledTrajectory'))
