"""
Thruster allocation, saturation and dynamics (thrusters.hpp).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Thrusters6', 'Thrusters8']
class Thrusters6:
    """
    N = 6 thrusters (thrusters.hpp): u = B f, minimum-norm allocation f = B^+ u with
    B^+ = B^T (B B^T)^-1 computed once, per-thruster limits enforced by clipping or by one
    scale factor (which keeps the wrench direction), optional first-order lag T f' = f_s - f.
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, allocation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], f_min: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., f_max: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., saturation: typing.Any = 'scale', time_constant: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Parameters
        ----------
        allocation : array_like (6, 6)
            B: column i is (d_i, r_i x d_i), the wrench of a unit force of thruster i; rank 6.
        f_min, f_max : float or (6,)
            Thrust limits, N, f_min <= 0 <= f_max (+-inf: no limit).
        saturation : {'scale', 'clip', 'none'}
        time_constant : float
            s, >= 0 (0: no thruster dynamics).
        
        Raises
        ------
        ValueError
            For a wrong shape, NaN, rank < 6, or inconsistent limits.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def allocate(self, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The minimum-norm forces f = B^+ u (N,) with B f = u.
        """
    def saturate(self, f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"], bool]:
        """
        (f_s, limited): the forces within the limits, and whether any limit acted.
        """
    def wrench(self, f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The body-frame wrench B f (6,).
        """
    @property
    def allocation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        B (6, N).
        """
    @property
    def count(self) -> int:
        """
        Number of thrusters N.
        """
    @property
    def f_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Upper limits, N.
        """
    @property
    def f_min(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        Lower limits, N.
        """
    @property
    def pass_through(self) -> bool:
        """
        Whether every finite command is applied as it is: B = I, no lag and no limit a finite
        force reaches (the thrusters of a scenario without a [thrusters] section).
        """
    @property
    def pseudo_inverse(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        """
        B^+ (N, 6).
        """
    @property
    def saturation(self) -> str:
        ...
    @property
    def time_constant(self) -> float:
        """
        s.
        """
class Thrusters8:
    """
    N = 8 thrusters (thrusters.hpp): u = B f, minimum-norm allocation f = B^+ u with
    B^+ = B^T (B B^T)^-1 computed once, per-thruster limits enforced by clipping or by one
    scale factor (which keeps the wrench direction), optional first-order lag T f' = f_s - f.
    """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, allocation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], f_min: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., f_max: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., saturation: typing.Any = 'scale', time_constant: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Parameters
        ----------
        allocation : array_like (6, 8)
            B: column i is (d_i, r_i x d_i), the wrench of a unit force of thruster i; rank 6.
        f_min, f_max : float or (8,)
            Thrust limits, N, f_min <= 0 <= f_max (+-inf: no limit).
        saturation : {'scale', 'clip', 'none'}
        time_constant : float
            s, >= 0 (0: no thruster dynamics).
        
        Raises
        ------
        ValueError
            For a wrong shape, NaN, rank < 6, or inconsistent limits.
        """
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def allocate(self, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        The minimum-norm forces f = B^+ u (N,) with B f = u.
        """
    def saturate(self, f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"], bool]:
        """
        (f_s, limited): the forces within the limits, and whether any limit acted.
        """
    def wrench(self, f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The body-frame wrench B f (6,).
        """
    @property
    def allocation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 8]"]:
        """
        B (6, N).
        """
    @property
    def count(self) -> int:
        """
        Number of thrusters N.
        """
    @property
    def f_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        Upper limits, N.
        """
    @property
    def f_min(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 1]"]:
        """
        Lower limits, N.
        """
    @property
    def pass_through(self) -> bool:
        """
        Whether every finite command is applied as it is: B = I, no lag and no limit a finite
        force reaches (the thrusters of a scenario without a [thrusters] section).
        """
    @property
    def pseudo_inverse(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 6]"]:
        """
        B^+ (N, 6).
        """
    @property
    def saturation(self) -> str:
        ...
    @property
    def time_constant(self) -> float:
        """
        s.
        """
