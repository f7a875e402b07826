"""Bad input at the Python boundary, and singular and extreme configurations (docs/robustness.md).

The first half is a table: every public function and constructor, every argument, every kind of
bad value (NaN, Inf, wrong shape, wrong dtype, non-positive where positive is required, rotations
beyond auvtrack.so3.ROTATION_TOLERANCE) -> ValueError naming the argument and the problem.
"""

import math
import re

import auvtrack
import numpy as np
import pytest
from auvtrack import Pose, State, Vehicle, VirtualVelocity, rk4_step, simulate, so3
from auvtrack.controllers import EulerAdaptive, EulerRise, HierarchicalAdaptive, HierarchicalRise
from auvtrack.trajectories import Helix, PitchLoop, Reference, Trajectory

NAN, INF = float("nan"), float("inf")
TOL = so3.ROTATION_TOLERANCE

ODIN = Vehicle.odin()
REF = Helix().at(1.0)
STATE = State(R=so3.rot_z(0.3), p=[4.0, 0.5, 0.0], V=[0.1, 0, 0, 0, 0, 0.01])


# --- Bad values by kind of argument: (label, value, what the message must say) -----------------


def _real_bads():
    return [
        ("nan", NAN, "finite"),
        ("inf", INF, "finite"),
        ("-inf", -INF, "finite"),
        ("bool", True, "real number"),
        ("str", "1.0", "real number"),
        ("None", None, "real number"),
        ("complex", 1j, "real number"),
        ("huge int", 10**400, "finite"),
        ("1-element array", np.array([1.0]), "real number"),
    ]


def _positive_bads():
    return _real_bads() + [("zero", 0.0, "> 0"), ("negative", -1.0, "> 0")]


def _array_bads(shape):
    good = np.ones(shape)
    nan = good.copy()
    nan.flat[-1] = NAN
    inf = good.copy()
    inf.flat[0] = -INF
    wrong = np.ones(shape[:-1] + (shape[-1] + 1,))
    return [
        ("nan entry", nan, "finite"),
        ("inf entry", inf, "finite"),
        ("wrong shape", wrong, "shape"),
        ("scalar", 1.0, "shape"),
        ("extra axis", good[None], "shape"),
        ("bool dtype", good.astype(bool), "real numbers"),
        ("complex dtype", good.astype(complex), "real numbers"),
        ("str dtype", good.astype(str), "real numbers"),
        ("ragged", [[1.0], [1.0, 2.0]], "array"),
        ("object", object(), "real numbers"),
    ]


def _required_array_bads(shape):
    return _array_bads(shape) + [("None", None, "must be an array")]


def _rotation_bads():
    beyond = so3.rot_z(0.4) + 10 * TOL * np.eye(3)
    return _required_array_bads((3, 3)) + [
        ("scaled", 1.01 * np.eye(3), "rotation matrix"),
        ("beyond tolerance", beyond, "rotation matrix"),
        ("reflection", np.diag([1.0, 1.0, -1.0]), r"det\("),
        ("singular", np.zeros((3, 3)), r"det\("),
        ("huge", 1e300 * np.eye(3), "rotation matrix"),
    ]


def _optional_rotation_bads():
    return [b for b in _rotation_bads() if b[0] != "None"]


def _optional_array_bads(shape):
    return _array_bads(shape)


def _gain_bads(n, lower="> 0", allow_inf=False):
    inf_case = [] if allow_inf else [("inf", INF, "finite")]
    return inf_case + [
        ("nan", NAN, "finite"),
        ("-inf", -INF, "finite"),
        ("nan entry", [1.0] * (n - 1) + [NAN], "finite"),
        ("wrong length", [1.0] * (n + 1), rf"shape \({n},\)"),
        ("2-d", np.ones((n, 1)), rf"shape \({n},\)"),
        ("bool", True, "real numbers"),
        ("str", "1", "real numbers"),
        ("None", None, "must be an array"),
        ("below range", -1.0, lower),
    ]


# --- The public API: (name, call(**kwargs), {argument: valid value}, {argument: bad values}) ---


def _controller_step(cls):
    def call(t=0.5, dt=1e-3):
        return cls().step(t, STATE, REF, dt)

    return call


API = [
    ("so3.hat", so3.hat, {"w": [0.1, 0.2, 0.3]}, {"w": _required_array_bads((3,))}),
    ("so3.vee", so3.vee, {"W": np.eye(3)}, {"W": _required_array_bads((3, 3))}),
    ("so3.exp", so3.exp, {"w": [0.1, 0.2, 0.3]}, {"w": _required_array_bads((3,))}),
    ("so3.log", so3.log, {"R": np.eye(3)}, {"R": _rotation_bads()}),
    ("so3.angle", so3.angle, {"R": np.eye(3)}, {"R": _rotation_bads()}),
    (
        "so3.angle_between",
        so3.angle_between,
        {"R_a": np.eye(3), "R_b": np.eye(3)},
        {"R_a": _rotation_bads(), "R_b": _rotation_bads()},
    ),
    (
        "so3.project",
        so3.project,
        {"M": np.eye(3)},
        {
            "M": _required_array_bads((3, 3))
            + [
                ("singular", np.zeros((3, 3)), "non-singular"),
                ("rank 2", np.diag([1.0, 1.0, 0.0]), "non-singular"),
            ]
        },
    ),
    ("so3.rot_x", so3.rot_x, {"angle": 0.1}, {"angle": _real_bads()}),
    ("so3.rot_y", so3.rot_y, {"angle": 0.1}, {"angle": _real_bads()}),
    ("so3.rot_z", so3.rot_z, {"angle": 0.1}, {"angle": _real_bads()}),
    (
        "so3.from_euler_zyx",
        so3.from_euler_zyx,
        {"roll": 0.1, "pitch": 0.2, "yaw": 0.3},
        {"roll": _real_bads(), "pitch": _real_bads(), "yaw": _real_bads()},
    ),
    ("so3.to_euler_zyx", so3.to_euler_zyx, {"R": np.eye(3)}, {"R": _rotation_bads()}),
    (
        "Pose",
        Pose,
        {"R": np.eye(3), "p": [1.0, 2.0, 3.0]},
        {"R": _optional_rotation_bads(), "p": _optional_array_bads((3,))},
    ),
    (
        "Pose.act",
        lambda x: Pose().act(x),
        {"x": [1.0, 2.0, 3.0]},
        {"x": _required_array_bads((3,))},
    ),
    (
        "State",
        State,
        {"R": np.eye(3), "p": [1.0, 2.0, 3.0], "V": np.zeros(6)},
        {
            "R": _optional_rotation_bads(),
            "p": _optional_array_bads((3,)),
            "V": _optional_array_bads((6,)),
        },
    ),
    ("State.R=", lambda R: setattr(State(), "R", R), {"R": np.eye(3)}, {"R": _rotation_bads()}),
    (
        "State.p=",
        lambda p: setattr(State(), "p", p),
        {"p": np.zeros(3)},
        {"p": _required_array_bads((3,))},
    ),
    (
        "State.V=",
        lambda V: setattr(State(), "V", V),
        {"V": np.zeros(6)},
        {"V": _required_array_bads((6,))},
    ),
    (
        "Vehicle",
        Vehicle,
        {
            "M": 100 * np.eye(6),
            "D_linear": np.ones(6),
            "D_quadratic": np.ones(6),
            "W": 10.0,
            "B": 10.0,
            "r_g": np.zeros(3),
            "r_b": np.zeros(3),
        },
        {
            "M": _required_array_bads((6, 6))
            + [
                ("not SPD", -np.eye(6), "positive definite"),
                ("not symmetric", np.eye(6) + np.triu(np.ones((6, 6)), 1), "symmetric"),
            ],
            "D_linear": _required_array_bads((6,)) + [("negative", -np.ones(6), "dissipative")],
            "D_quadratic": _required_array_bads((6,)) + [("negative", -np.ones(6), ">= 0")],
            "W": _real_bads() + [("negative", -1.0, ">= 0")],
            "B": _real_bads() + [("negative", -1.0, ">= 0")],
            "r_g": _required_array_bads((3,)),
            "r_b": _required_array_bads((3,)),
        },
    ),
    ("Vehicle.coriolis", ODIN.coriolis, {"V": np.zeros(6)}, {"V": _required_array_bads((6,))}),
    ("Vehicle.damping", ODIN.damping, {"V": np.zeros(6)}, {"V": _required_array_bads((6,))}),
    ("Vehicle.restoring", ODIN.restoring, {"R": np.eye(3)}, {"R": _rotation_bads()}),
    (
        "Vehicle.acceleration",
        ODIN.acceleration,
        {"R": np.eye(3), "V": np.zeros(6), "u": np.zeros(6), "d": None},
        {
            "R": _rotation_bads(),
            "V": _required_array_bads((6,)),
            "u": _required_array_bads((6,)),
            "d": _optional_array_bads((6,)),
        },
    ),
    (
        "rk4_step",
        lambda u, dt, d: rk4_step(ODIN, STATE, u, dt, d),
        {"u": np.zeros(6), "dt": 1e-3, "d": None},
        {"u": _required_array_bads((6,)), "dt": _positive_bads(), "d": _optional_array_bads((6,))},
    ),
    (
        "Reference",
        Reference,
        {"R": np.eye(3), "p": np.zeros(3), "v": None, "w": None, "v_dot": None, "w_dot": None},
        {
            "R": _rotation_bads(),
            "p": _required_array_bads((3,)),
            "v": _optional_array_bads((3,)),
            "w": _optional_array_bads((3,)),
            "v_dot": _optional_array_bads((3,)),
            "w_dot": _optional_array_bads((3,)),
        },
    ),
    (
        "Helix",
        Helix,
        {"radius": 2.0, "rate": 0.1, "climb": 0.05},
        {"radius": _positive_bads(), "rate": _real_bads(), "climb": _real_bads()},
    ),
    ("Helix.at", lambda t: Helix().at(t), {"t": 1.0}, {"t": _real_bads()}),
    (
        "PitchLoop",
        PitchLoop,
        {"rate": 0.1, "climb": 0.05},
        {"rate": _real_bads(), "climb": _real_bads()},
    ),
    ("PitchLoop.at", lambda t: PitchLoop().at(t), {"t": 1.0}, {"t": _real_bads()}),
    (
        "VirtualVelocity",
        VirtualVelocity,
        {"k1": 1.0, "k2": 1.0},
        {"k1": _positive_bads(), "k2": _positive_bads()},
    ),
    (
        "HierarchicalAdaptive",
        HierarchicalAdaptive,
        {
            "k1": 4.0,
            "k2": 1.4,
            "f": 1.0,
            "delta": 0.1,
            "theta0": 1.0,
            "leakage": 0.0,
            "theta_max": INF,
        },
        {
            "k1": _positive_bads(),
            "k2": _positive_bads(),
            "f": _gain_bads(5),
            "delta": _gain_bads(5),
            "theta0": _gain_bads(5, ">= 0"),
            "leakage": _gain_bads(5, ">= 0"),
            "theta_max": _gain_bads(5, "> 0", allow_inf=True)
            + [("below theta0", 0.5, ">= theta0")],
        },
    ),
    (
        "HierarchicalRise",
        HierarchicalRise,
        {"k1": 1.0, "k2": 0.7, "k": 200.0, "beta0": 20.0},
        {
            "k1": _positive_bads(),
            "k2": _positive_bads(),
            "k": _real_bads() + [("one", 1.0, "> 1")],
            "beta0": _real_bads() + [("one", 1.0, "> 1")],
        },
    ),
    (
        "EulerAdaptive",
        EulerAdaptive,
        {"sigma": 1.0, "f": 1.0, "delta": 0.1, "theta0": 1.0, "leakage": 0.0, "theta_max": INF},
        {
            "sigma": _positive_bads(),
            "f": _gain_bads(4),
            "delta": _gain_bads(4),
            "theta0": _gain_bads(4, ">= 0"),
            "leakage": _gain_bads(4, ">= 0"),
            "theta_max": _gain_bads(4, "> 0", allow_inf=True)
            + [("below theta0", 0.5, ">= theta0")],
        },
    ),
    (
        "EulerRise",
        EulerRise,
        {"alpha1": 1.0, "alpha2": 1.0, "ks": 200.0, "beta": 20.0},
        {
            "alpha1": _positive_bads(),
            "alpha2": _positive_bads(),
            "ks": _positive_bads(),
            "beta": _real_bads() + [("negative", -1.0, ">= 0")],
        },
    ),
    *[
        (
            f"{cls.__name__}.step",
            _controller_step(cls),
            {"t": 0.5, "dt": 1e-3},
            {"t": _real_bads(), "dt": _positive_bads()},
        )
        for cls in (HierarchicalAdaptive, HierarchicalRise, EulerAdaptive, EulerRise)
    ],
    (
        "simulate",
        lambda duration, dt, control_period, record_every: simulate(
            ODIN,
            HierarchicalRise(),
            Helix(),
            duration,
            dt=dt,
            control_period=control_period,
            record_every=record_every,
        ),
        {"duration": 0.01, "dt": 1e-3, "control_period": None, "record_every": 1},
        {
            "duration": [b for b in _real_bads() if b[0] != "huge int"]
            + [("negative", -1.0, ">= 0")],
            "dt": [b for b in _positive_bads() if b[0] != "huge int"],
            "control_period": [
                ("nan", NAN, "finite"),
                ("zero", 0.0, "> 0"),
                ("str", "1", "real number"),
                ("not a multiple", 1.5e-3, "integer multiple"),
            ],
            "record_every": [
                ("zero", 0, ">= 1"),
                ("float", 1.5, "integer"),
                ("bool", True, "integer"),
                ("str", "1", "integer"),
            ],
        },
    ),
]

# Arguments whose message comes from the C++ gains check ("k1 must be finite and > 0").
_CHECKED_IN_CPP = {"k1", "k2", "k", "beta0", "sigma", "alpha1", "alpha2", "ks", "beta"}


def _cases():
    for name, call, valid, bads in API:
        for arg, values in bads.items():
            for label, value, fragment in values:
                if (
                    arg in _CHECKED_IN_CPP
                    and fragment in ("finite", "> 0", "> 1", ">= 0")
                    and label != "huge int"
                ):
                    fragment = "finite and"  # "k1 must be finite and > 0"
                yield pytest.param(call, valid, arg, value, fragment, id=f"{name}-{arg}-{label}")


@pytest.mark.parametrize("call, valid, arg, value, fragment", list(_cases()))
def test_bad_argument_raises_value_error_naming_it(call, valid, arg, value, fragment):
    kwargs = dict(valid)
    kwargs[arg] = value
    with pytest.raises(ValueError) as info:
        call(**kwargs)
    message = str(info.value)
    assert arg in message, message
    assert re.search(fragment, message), message


@pytest.mark.parametrize("name, call, valid", [pytest.param(n, c, v, id=n) for n, c, v, _ in API])
def test_valid_arguments_of_the_table_are_accepted(name, call, valid):
    call(
        **valid
    )  # the table's "valid" column really is valid: every bad case differs in one argument


def test_the_table_covers_the_public_api():
    names = {entry[0] for entry in API}
    for fn in so3.__all__:
        if fn != "ROTATION_TOLERANCE":
            assert f"so3.{fn}" in names
    for cls in (
        "Pose",
        "State",
        "Vehicle",
        "Reference",
        "Helix",
        "PitchLoop",
        "VirtualVelocity",
        "HierarchicalAdaptive",
        "HierarchicalRise",
        "EulerAdaptive",
        "EulerRise",
        "rk4_step",
        "simulate",
    ):
        assert cls in names
    assert sum(len(v) for entry in API for v in entry[3].values()) > 500


def test_wrong_python_class_is_a_type_error():
    # Arguments typed as auvtrack classes (State, Reference, Vehicle) are checked by pybind11's
    # dispatch, which raises TypeError: the usual Python convention for a wrong type.
    with pytest.raises(TypeError):
        HierarchicalRise().step(0.0, None, REF, 1e-3)
    with pytest.raises(TypeError):
        rk4_step(ODIN, "state", np.zeros(6), 1e-3)


# --- What is accepted: integer and float32 input, rotations within tolerance (projected) --------


def test_integer_and_float32_arrays_and_numpy_scalars_are_accepted():
    assert np.array_equal(so3.hat(np.array([1, 2, 3])), so3.hat([1.0, 2.0, 3.0]))
    assert np.allclose(
        State(R=np.eye(3, dtype=np.int32), p=np.zeros(3, dtype=np.float32)).R, np.eye(3)
    )
    assert so3.rot_x(np.float32(0.5))[1, 1] == pytest.approx(math.cos(0.5), rel=1e-7)
    assert Helix(radius=np.int64(3)).radius == 3.0
    assert HierarchicalAdaptive(f=np.arange(1, 6)).f.tolist() == [1, 2, 3, 4, 5]


@pytest.mark.parametrize(
    "make",
    [
        lambda R: State(R=R).R,
        lambda R: Pose(R=R).R,
        lambda R: Reference(R, np.zeros(3)).R,
        lambda R: so3.exp(so3.log(R)),
    ],
)
def test_rotation_within_tolerance_is_projected_and_beyond_it_rejected(make, rng):
    R = so3.exp(rng.normal(size=3))
    direction = rng.normal(size=(3, 3))
    direction /= np.linalg.norm(direction)

    def perturbed(target):  # R + s D with |M^T M - I|_F = target (to first order)
        s = target / np.linalg.norm(R.T @ direction + direction.T @ R)
        return R + s * direction

    inside = perturbed(0.5 * TOL)
    assert np.linalg.norm(inside.T @ inside - np.eye(3)) < TOL
    out = make(inside)
    assert np.linalg.norm(out.T @ out - np.eye(3)) < 1e-14  # projected onto SO(3)
    assert np.linalg.det(out) == pytest.approx(1.0, abs=1e-14)
    assert np.linalg.norm(out - inside) < TOL
    outside = perturbed(2.0 * TOL)
    assert np.linalg.norm(outside.T @ outside - np.eye(3)) > TOL
    with pytest.raises(ValueError, match=r"rotation matrix.*ROTATION_TOLERANCE"):
        make(outside)


# --- Results that would overflow are errors, never silent NaN ---------------------------------


def test_overflowing_results_raise_instead_of_returning_nan():
    with pytest.raises(ValueError, match="acceleration is not finite"):
        ODIN.acceleration(np.eye(3), np.full(6, 1e200), np.zeros(6))
    with pytest.raises(ValueError, match="rk4_step produced a non-finite state"):
        rk4_step(ODIN, State(), np.full(6, 1e308), 1e-3)
    with pytest.raises(ValueError, match=r"C\(V\) is not finite"):
        ODIN.coriolis(np.full(6, 1e307))
    with pytest.raises(ValueError, match=r"vee\(W\) is not finite"):
        so3.vee(np.array([[0, 1.7e308, 0], [-1.7e308, 0, 0], [0, 0, 0]]))
    with pytest.raises(ValueError, match=r"t = 10 gives a non-finite reference"):
        Helix(rate=1e308).at(10.0)
    with pytest.raises(ValueError, match="composed position"):
        Pose(p=[1.7e308, 0, 0]).compose(Pose(p=[1.7e308, 0, 0]))
    ref = Helix().at(1e300)  # finite t far away: a finite reference
    assert np.all(np.isfinite(ref.p)) and np.all(np.isfinite(ref.R))


def test_exp_is_a_rotation_for_every_finite_vector():
    for w in ([1e7, 0, 0], [1e200, -1e200, 3e150], [1.7e308, 0, 0], [0, 5e-324, 0]):
        R = so3.exp(w)
        assert np.all(np.isfinite(R))
        assert np.linalg.norm(R.T @ R - np.eye(3)) < 1e-12 and np.linalg.det(R) > 0
    # Periodic along the axis: the reduction modulo 2 pi agrees with the direct formula.
    axis = np.array([0.6, 0.0, 0.8])
    assert np.allclose(
        so3.exp(1e6 * axis), so3.exp(math.remainder(1e6, 2 * math.pi) * axis), atol=1e-9
    )
    assert np.allclose(so3.exp(1e6 * axis), so3.exp((1e6 - 2 * math.pi) * axis), atol=1e-9)
    with pytest.raises(ValueError, match="w is too long"):
        so3.exp([1.7e308, 1.7e308, 1.7e308])


def test_project_is_scale_invariant():
    for scale in (1e-300, 1e-5, 1.0, 1e300):
        assert np.allclose(so3.project(scale * so3.rot_y(0.3)), so3.rot_y(0.3), atol=1e-14)


# --- Controller faults reach Python as ValueError and leave the state unchanged ---------------


@pytest.mark.parametrize("cls", [HierarchicalAdaptive, HierarchicalRise, EulerAdaptive, EulerRise])
def test_step_overflow_is_an_error_and_keeps_the_internal_state(cls):
    c = cls()
    for k in range(3):
        c.step(k * 1e-3, STATE, REF, 1e-3)
    before = {
        n: np.copy(getattr(c, n))
        for n in ("theta", "integral", "sign_integral", "e0", "e2_0")
        if hasattr(c, n)
    }
    with pytest.raises(ValueError, match="would overflow.*state was left unchanged"):
        c.step(0.003, STATE, REF, 1.7e308)
    for name, value in before.items():
        assert np.array_equal(getattr(c, name), value), name
    c.step(0.003, STATE, REF, 1e-3)  # and it goes on


@pytest.mark.parametrize("cls", [EulerAdaptive, EulerRise])
@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2])
def test_euler_baselines_refuse_to_act_at_the_pitch_singularity(cls, pitch):
    singular = State(R=so3.from_euler_zyx(0.2, pitch, -0.4), p=[1, 0, 0])
    with pytest.raises(ValueError, match="Euler-angle singularity"):
        cls().step(0.0, singular, REF, 1e-3)
    with pytest.raises(ValueError, match="Euler-angle singularity"):
        cls().step(0.0, STATE, Reference(so3.rot_y(pitch), np.zeros(3)), 1e-3)


@pytest.mark.parametrize("cls", [HierarchicalAdaptive, HierarchicalRise])
@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2])
def test_hierarchical_controllers_are_smooth_through_the_pitch_singularity(cls, pitch):
    ref = Reference(so3.rot_y(pitch + 0.2), np.zeros(3), v=[0.1, 0, 0], w=[0, -0.1, 0])

    def u(s):
        c = cls(theta0=1.0) if cls is HierarchicalAdaptive else cls()
        c.step(0.0, State(R=so3.from_euler_zyx(0.3, pitch, 0.1), p=[1, 0, 0]), ref, 1e-3)  # e(0)
        return c.step(
            1e-3, State(R=so3.from_euler_zyx(0.3, pitch + s, 0.1), p=[1, 0, 0]), ref, 1e-3
        )

    u0 = u(0.0)
    slope = np.linalg.norm(u(1e-3) - u(-1e-3)) / 2e-3 + 1.0
    for s in (-1e-6, -1e-12, 1e-12, 1e-6):
        assert np.linalg.norm(u(s) - u0) <= 2 * slope * abs(s) + 1e-9


# --- Singular and extreme configurations of the kinematic level -------------------------------

K1, K2 = 4.0, math.sqrt(2.0)
VV = VirtualVelocity(K1, K2)


def test_rotation_error_exactly_pi_and_just_short_of_it(rng):
    bound = 4 * math.sqrt(2) * K2  # |w_r - w_d| <= 2 k2 * 2 sqrt(2), eq. (19)
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        R_d = so3.exp(rng.normal(size=3))
        ref = Reference(R_d, np.zeros(3), w=[0.0, 0.0, 0.1])
        at_pi = VV.evaluate(State(R=R_d @ so3.exp(np.pi * axis)), ref)
        assert np.all(np.isfinite(at_pi[0])) and np.all(np.isfinite(at_pi[1]))
        assert np.linalg.norm(at_pi[0][3:] - ref.w) == pytest.approx(bound, rel=1e-12)
        V_r, V_r_dot = VV.evaluate(State(R=R_d @ so3.exp((np.pi - 1e-12) * axis)), ref)
        correction = V_r[3:] - ref.w
        assert np.linalg.norm(correction) == pytest.approx(bound, rel=1e-10)
        assert correction @ axis / np.linalg.norm(correction) < -0.999  # turns back, full strength
        assert np.all(np.isfinite(V_r_dot))
    assert so3.angle(np.diag([1.0, -1.0, -1.0])) == np.pi


@pytest.mark.parametrize("offset", [0.0, 1e-300, 5e-324, 1e-160])
def test_position_error_zero_and_tiny(offset):
    ref = Reference(so3.rot_z(0.2), np.zeros(3), v=[0.2, 0, 0.05], w=[0, 0, -0.1])
    x = State(R=so3.rot_x(0.1), p=[offset, 0, 0], V=[0.1, 0.2, 0, 0, 0.01, 0])
    V_r, V_r_dot = VV.evaluate(x, ref)
    V_r0, V_r_dot0 = VV.evaluate(State(R=x.R, V=x.V), ref)
    assert np.all(np.isfinite(V_r)) and np.all(np.isfinite(V_r_dot))
    assert np.allclose(V_r, V_r0, atol=1e-15) and np.allclose(V_r_dot, V_r_dot0, atol=1e-14)
    if offset == 0.0:
        assert np.allclose(V_r[:3], x.R.T @ ref.R @ ref.v, atol=1e-15)  # g(0) = 1: pure feedforward


@pytest.mark.parametrize("distance", [1e6, 1e9, 1e15, 1e100])
def test_large_position_error_keeps_v_r_bounded(distance, rng):
    for _ in range(20):
        ref = Helix().at(rng.uniform(0, 100))
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        x = State(
            R=so3.exp(rng.normal(size=3)), p=ref.p + distance * direction, V=rng.normal(size=6)
        )
        V_r, V_r_dot = VV.evaluate(x, ref)
        assert np.linalg.norm(V_r[:3]) <= (K1 + np.linalg.norm(ref.v)) * (1 + 1e-12)
        assert np.all(np.isfinite(V_r_dot))
        for cls in (HierarchicalAdaptive, HierarchicalRise, EulerAdaptive, EulerRise):
            assert np.all(np.isfinite(cls().step(0.0, x, ref, 1e-3)))


def test_virtual_velocity_finite_for_position_errors_beyond_1e154():
    V_r, V_r_dot = VV.evaluate(State(p=[1e200, 0, 0]), Helix().at(0.0))
    assert np.all(np.isfinite(V_r_dot))


@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2])
def test_to_euler_zyx_at_exactly_ninety_degrees(pitch):
    for roll in (0.0, 0.3, -2.0):
        for yaw in (0.0, 0.5, 3.0):
            R = so3.from_euler_zyx(roll, pitch, yaw)
            angles = so3.to_euler_zyx(R)
            assert np.all(np.isfinite(angles))
            assert angles[1] == pytest.approx(pitch, abs=1e-15)
            assert np.allclose(so3.from_euler_zyx(*angles), R, atol=1e-15)


def test_to_euler_zyx_is_a_valid_decomposition_just_short_of_ninety_degrees():
    for gap in (1e-15, 1e-14, 1e-12, 1e-10):
        for sign in (1.0, -1.0):
            R = so3.from_euler_zyx(0.3, sign * (np.pi / 2 - gap), 0.5)
            assert so3.angle_between(so3.from_euler_zyx(*so3.to_euler_zyx(R)), R) < 1e-9


# --- Simulation: zero length, extreme steps, memory -------------------------------------------


@pytest.mark.parametrize("duration", [0.0, 0.4e-3])
def test_zero_length_run_records_the_initial_state(duration):
    r = simulate(ODIN, HierarchicalAdaptive(), Helix(), duration)
    assert r.t.tolist() == [0.0] and not r.diverged
    assert np.array_equal(r.p[0], [5.0, 0.0, 0.0]) and r.u.shape == (1, 6)


@pytest.mark.parametrize("dt", [1e-6, 0.05, 0.5, 5.0])
def test_very_small_and_very_large_steps(dt):
    r = simulate(ODIN, HierarchicalRise(), Helix(), min(200 * dt, 2.0), dt=dt)
    for name in ("t", "p", "R", "V", "u", "position_error", "rotation_error"):
        assert np.all(np.isfinite(getattr(r, name))), name
    if not r.diverged:
        assert len(r.t) == round(min(200 * dt, 2.0) / dt) + 1


def test_simulate_rejects_runs_that_do_not_fit():
    with pytest.raises(ValueError, match=r"2\*\*53"):
        simulate(ODIN, HierarchicalRise(), Helix(), 1.0, dt=1e-300)
    with pytest.raises(ValueError, match="memory: raise record_every"):
        simulate(ODIN, HierarchicalRise(), Helix(), 1e9, dt=1e-3)


def test_simulate_rejects_a_python_trajectory_returning_no_reference():
    class Forgetful(Trajectory):
        def __init__(self):
            super().__init__()

        def at(self, t):
            Helix().at(t)  # no return

    with pytest.raises(ValueError, match=r"trajectory.at\(t\) must return .*Reference.*NoneType"):
        simulate(ODIN, HierarchicalRise(), Forgetful(), 1.0)


# --- The adaptive law's options from Python ---------------------------------------------------


@pytest.mark.parametrize("cls, n", [(HierarchicalAdaptive, 5), (EulerAdaptive, 4)])
def test_leakage_and_theta_max_options(cls, n):
    c = cls()
    assert np.array_equal(c.leakage, np.zeros(n)) and np.all(np.isinf(c.theta_max))
    with pytest.raises(TypeError):  # keyword-only
        cls(1.0, 1.0, 0.1, 0.0, 0.5) if n == 4 else cls(4.0, 1.4, 1.0, 0.1, 0.0, "paper", 0.5)
    c = cls(leakage=np.linspace(0.1, 0.5, n), theta_max=2.0, theta0=1.0)
    assert np.allclose(c.leakage, np.linspace(0.1, 0.5, n)) and np.all(c.theta_max == 2.0)
    x = State(p=[3, 0, 0])
    ref = Reference(np.eye(3), np.zeros(3))
    for k in range(5000):
        c.step(k * 1e-3, x, ref, 1e-3)
        assert np.all(c.theta <= 2.0) and np.all(c.theta >= 1.0)
    assert np.any(c.theta == 2.0)  # the bound was reached and held


def test_default_law_is_the_papers():
    # Explicit leakage=0, theta_max=inf gives bit-identical runs to the defaults (the paper's law).
    a = simulate(ODIN, HierarchicalAdaptive(), PitchLoop(), 5.0)
    b = simulate(ODIN, HierarchicalAdaptive(leakage=0.0, theta_max=INF), PitchLoop(), 5.0)
    assert np.array_equal(a.u, b.u)
    leaky = simulate(ODIN, HierarchicalAdaptive(leakage=0.1), PitchLoop(), 5.0)
    assert not np.array_equal(a.u, leaky.u)


def test_module_exports_the_tolerance():
    assert auvtrack.so3.ROTATION_TOLERANCE == 1e-6
