"""Processor in the loop: the Cortex-M4F firmware, booted in QEMU, flies the simulated vehicle.

The firmware (``examples/pil/pil_main.cpp``: examples/firmware_loop's ``control_task.hpp`` and
``FixedRateController``, float, built with arm-none-eabi-g++) runs on QEMU's ``netduinoplus2``
machine (an STM32F405) and talks to this module over its USART1, which QEMU connects to a pipe
(``-serial stdio``). Each control period the host sends one navigation frame (the plant's state
rounded to float) and waits for the wrench; the plant is auvtrack's RK4 (``auvtrack.rk4_step``,
double, the same as ``simulate``) with u held over the period. The frames and the fault rules
are in ``examples/pil/pil_link.hpp`` and on the *Embedded* page of the documentation
("Processor in the loop").

The same link and task also build for the host (``examples/pil/pil_host_node.cpp``, ``target=
"host"``), so a PIL run can be compared with the host float build under the same plant and the
same frames.

Usage::

    auvtrack pil --controller 2+ --trajectory pitch_loop --duration 20 --out results/pil
"""

from __future__ import annotations

import argparse
import binascii
import math
import os
import select
import shutil
import signal
import struct
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from . import safe_io

if TYPE_CHECKING:  # the compiled core is imported when a run starts, so the CLI loads without it
    from . import _core
    from .simulation import SimulationResult

__all__ = [
    "CONTROLLERS",
    "CORRUPTIONS",
    "FirmwareTimeout",
    "PilError",
    "PilResult",
    "REPLY_SIZE",
    "REQUEST_SIZE",
    "Reply",
    "TRAJECTORIES",
    "add_subparser",
    "build_firmware",
    "build_host_node",
    "decode_reply",
    "encode_request",
    "find_source_dir",
    "main",
    "qemu_command",
    "run_pil",
    "save_result",
]

#: Controller name -> the firmware's FIRMWARE_CONTROLLER id (3 is the Euler baseline Controller 1).
CONTROLLERS: dict[str, int] = {"1+": 1, "2+": 2, "1": 3}
#: Trajectory name -> the firmware's FIRMWARE_TRAJECTORY id.
TRAJECTORIES: dict[str, int] = {"helix": 1, "pitch_loop": 2}

SYNC = b"\xa5\x5a"
REQUEST_SIZE = 81  # sync, type, seq u32, R f32[9], p f32[3], V f32[6], crc u16
REPLY_SIZE = 37  # sync, type, seq u32, u f32[6], fault u8, saturated u8, bad_frames u16, crc u16
LINK_FAULT = 0x80  # fault byte of an 'E' reply: kLinkFault | reason (1 checksum, 2 type)
PROTOCOL_VERSION = 1
_REQUEST = struct.Struct("<BI18f")
_REPLY = struct.Struct("<BI6fBBH")

#: What ``corrupt`` may do to a request frame (run_pil).
CORRUPTIONS = ("flip", "drop", "type", "sync", "duplicate")

_FAULT_NAMES = {
    0: "none",
    1: "non_finite_input",
    2: "invalid_period",
    3: "non_finite_output",
    4: "invalid_rotation",
    5: "invalid_configuration",
    6: "state_overflow",
    7: "euler_singularity",
}

#: arm-none-eabi-g++ flags of the image: cmake/toolchains/arm-none-eabi-cortex-m4f.cmake, Release.
ARM_FLAGS = (
    "-std=c++17",
    "-mcpu=cortex-m4",
    "-mfpu=fpv4-sp-d16",
    "-mfloat-abi=hard",
    "-mthumb",
    "-ffunction-sections",
    "-fdata-sections",
    "-fno-exceptions",
    "-fno-rtti",
    "-fno-threadsafe-statics",
    "-fno-math-errno",
    "-DEIGEN_NO_DEBUG",
    "-DEIGEN_DONT_VECTORIZE",
    "-DNDEBUG",
    "-O2",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Werror",
    "--specs=nano.specs",
    "--specs=nosys.specs",
    "-nostartfiles",
    "-Wl,--gc-sections",
)


class PilError(RuntimeError):
    """The PIL run could not start or the link broke (build failure, QEMU missing, bad hello)."""


class FirmwareTimeout(PilError):
    """The firmware stopped answering: no reply within the timeout."""


@dataclass(frozen=True)
class PilResult:
    """A PIL run: the closed loop as a normal result plus what the link saw.

    Attributes
    ----------
    result : SimulationResult
        One sample per control period (t, state, u, reference, errors), as ``simulate`` records
        with ``record_every = period / dt``.
    fault : ndarray (n,) of uint8
        The fault byte of each period's reply: 0, an auvtrack Fault code, or ``LINK_FAULT |
        reason`` for a frame the firmware rejected (then u = 0).
    saturated : ndarray (n,) of uint8
        The saturation bits of each reply.
    frames_sent, frames_received : int
        Request frames written (fillers excluded) and valid replies read.
    bad_frames : int
        Bad frames the firmware counted (from its last reply).
    link_faults : int
        Periods answered with an 'E' reply.
    wall_time : float
        Seconds from the hello to the last reply (boot and shutdown excluded).
    target : str
        "qemu" (the Cortex-M4F image in the emulator) or "host" (the same node built for the host).
    controller, trajectory : str
        What ran.
    retransmissions : int
        Frames sent again because neither a reply nor, after the filler, an 'E' came (a frame
        whose sync word was damaged never starts at the firmware).
    info : dict
        The child's command line and the count of replies that failed their checksum.
    """

    result: SimulationResult
    fault: np.ndarray
    saturated: np.ndarray
    frames_sent: int
    frames_received: int
    bad_frames: int
    link_faults: int
    wall_time: float
    target: str
    controller: str
    trajectory: str
    retransmissions: int = 0
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def frames_per_second(self) -> float:
        """Request/reply exchanges per second of wall time."""
        return self.frames_received / self.wall_time if self.wall_time > 0 else math.inf

    def summary(self) -> dict[str, Any]:
        """The figures of the run as a flat dict (final errors, max |u|, frames, wall time)."""
        r = self.result
        return {
            "target": self.target,
            "controller": self.controller,
            "trajectory": self.trajectory,
            "duration": float(r.t[-1]) if len(r.t) else 0.0,
            "control_period": r.control_period,
            "dt": r.dt,
            "diverged": r.diverged,
            "diverged_at": r.diverged_at,
            "fault": r.fault,
            "final_position_error": float(r.position_error[-1]),
            "final_rotation_error": float(r.rotation_error[-1]),
            "max_abs_u": float(np.max(np.abs(r.u))) if len(r.u) else 0.0,
            "frames_sent": self.frames_sent,
            "frames_received": self.frames_received,
            "bad_frames": self.bad_frames,
            "link_faults": self.link_faults,
            "retransmissions": self.retransmissions,
            "wall_time": self.wall_time,
            "frames_per_second": self.frames_per_second,
        }


# --- building ------------------------------------------------------------------------------------


def find_source_dir(start: Optional[Union[str, os.PathLike[str]]] = None) -> Path:
    """The auvtrack source tree (the directory holding examples/pil/pil_main.cpp).

    Looks at ``start``, ``$AUVTRACK_SOURCE_DIR``, the current directory and their parents, then
    the parents of this file (an in-tree or editable install).

    Raises
    ------
    PilError
        When no source tree is found.
    """
    candidates: list[Path] = []
    for c in (start, os.environ.get("AUVTRACK_SOURCE_DIR"), os.getcwd()):
        if c:
            p = Path(c).resolve()
            candidates += [p, *p.parents]
    candidates += list(Path(__file__).resolve().parents)
    for c in candidates:
        if (c / "examples" / "pil" / "pil_main.cpp").is_file():
            return c
    raise PilError(
        "the auvtrack source tree (examples/pil/pil_main.cpp) was not found; run from the "
        "repository or pass source_dir / --source (or set AUVTRACK_SOURCE_DIR)"
    )


def _eigen_include() -> str:
    for c in (
        os.environ.get("EIGEN3_INCLUDE_DIR"),
        "/usr/include/eigen3",
        "/usr/local/include/eigen3",
    ):
        if c and (Path(c) / "Eigen" / "Core").is_file():
            return c
    raise PilError("Eigen 3 headers not found (set EIGEN3_INCLUDE_DIR)")


def _sources(root: Path) -> list[Path]:
    files = list((root / "examples" / "pil").glob("*.[ch]pp"))
    files += list((root / "examples" / "firmware_loop").glob("*.[hl]*"))
    files += list((root / "cpp" / "include" / "auvtrack").glob("*.hpp"))
    return files


def _stale(target: Path, sources: Sequence[Path]) -> bool:
    if not target.is_file():
        return True
    t = target.stat().st_mtime
    return any(s.stat().st_mtime > t for s in sources)


def _compile(cmd: list[str], what: str) -> None:
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise PilError(
            f"building {what} failed ({proc.returncode}):\n{' '.join(cmd)}\n{proc.stderr}"
        )


def _period_tag(period: float) -> str:
    return f"{round(period * 1e6)}us"


def build_firmware(
    controller: str,
    trajectory: str,
    period: float = 1e-3,
    *,
    source_dir: Optional[Union[str, os.PathLike[str]]] = None,
    build_dir: Optional[Union[str, os.PathLike[str]]] = None,
    limit: Optional[float] = None,
) -> Path:
    """Builds (when stale) the Cortex-M4F PIL image for one controller and trajectory.

    Parameters
    ----------
    controller : {"1+", "2+", "1"}
        Controller 1+, 2+, or the Euler-angle baseline Controller 1.
    trajectory : {"helix", "pitch_loop"}
        The desired trajectory compiled into the image.
    period : float
        Control period, s (the firmware's t = seq * period).
    source_dir, build_dir : path, optional
        The auvtrack tree (found by find_source_dir) and where the ELF goes (<source>/build/pil).
    limit : float, optional
        Per-axis |u_i| limit, N and N m (none by default).

    Returns
    -------
    Path
        The ELF image.
    """
    _check_choice(controller, CONTROLLERS, "controller")
    _check_choice(trajectory, TRAJECTORIES, "trajectory")
    root = find_source_dir(source_dir)
    out_dir = Path(build_dir) if build_dir else root / "build" / "pil"
    out_dir.mkdir(parents=True, exist_ok=True)
    cxx = shutil.which("arm-none-eabi-g++")
    if cxx is None:
        raise PilError(
            "arm-none-eabi-g++ not found; apt-get install gcc-arm-none-eabi "
            "libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib"
        )
    tag = f"{CONTROLLERS[controller]}_{trajectory}_{_period_tag(period)}"
    if limit is not None:
        tag += f"_limit{limit:g}"
    elf = out_dir / f"pil_{tag}.elf"
    fw = root / "examples" / "firmware_loop"
    if _stale(elf, _sources(root)):
        cmd = [
            cxx,
            *ARM_FLAGS,
            f"-DFIRMWARE_CONTROLLER={CONTROLLERS[controller]}",
            f"-DFIRMWARE_TRAJECTORY={TRAJECTORIES[trajectory]}",
            f"-DFIRMWARE_PERIOD={period!r}",
            f"-I{root / 'cpp' / 'include'}",
            "-isystem",
            _eigen_include(),
            f"-I{fw}",
            f"-T{fw / 'cortex_m4f.ld'}",
            str(root / "examples" / "pil" / "pil_main.cpp"),
            str(fw / "startup_cortex_m4f.cpp"),
            "-o",
            str(elf),
        ]
        if limit is not None:
            cmd.insert(-4, f"-DFIRMWARE_LIMIT={float(limit)!r}")
        _compile(cmd, f"the PIL image {elf.name}")
    return elf


def build_host_node(
    *,
    source_dir: Optional[Union[str, os.PathLike[str]]] = None,
    build_dir: Optional[Union[str, os.PathLike[str]]] = None,
) -> Path:
    """Builds (when stale) ``pil_host_node``: the PIL node and task for the host, on stdio.

    Returns
    -------
    Path
        The executable (<source>/build/pil/pil_host_node unless build_dir says otherwise).
    """
    root = find_source_dir(source_dir)
    out_dir = Path(build_dir) if build_dir else root / "build" / "pil"
    out_dir.mkdir(parents=True, exist_ok=True)
    exe = out_dir / "pil_host_node"
    cxx = os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++")
    if cxx is None:
        raise PilError("no host C++ compiler (g++) found")
    if _stale(exe, _sources(root)):
        _compile(
            [
                cxx,
                "-std=c++17",
                "-O2",
                "-Wall",
                "-Wextra",
                "-Wpedantic",
                "-Werror",
                "-Wno-array-bounds",  # GCC 12's false positive in Eigen (examples/firmware_loop)
                f"-I{root / 'cpp' / 'include'}",
                "-isystem",
                _eigen_include(),
                f"-I{root / 'examples' / 'firmware_loop'}",
                str(root / "examples" / "pil" / "pil_host_node.cpp"),
                "-o",
                str(exe),
            ],
            "pil_host_node",
        )
    return exe


# --- the link ------------------------------------------------------------------------------------


def _crc16(data: bytes) -> int:
    # CRC-16/CCITT-FALSE: polynomial 0x1021, initial value 0xFFFF, no reflection, no final xor.
    return binascii.crc_hqx(data, 0xFFFF)


def encode_request(kind: str, seq: int, R: np.ndarray, p: np.ndarray, V: np.ndarray) -> bytes:
    """One host -> firmware frame (81 bytes): kind 'N' (navigation sample) or 'Q' (stop)."""
    body = _REQUEST.pack(
        ord(kind),
        seq & 0xFFFFFFFF,
        *np.asarray(R, dtype=np.float32).ravel(),
        *np.asarray(p, dtype=np.float32),
        *np.asarray(V, dtype=np.float32),
    )
    return SYNC + body + struct.pack("<H", _crc16(body))


@dataclass(frozen=True)
class Reply:
    """A decoded firmware -> host frame."""

    kind: str
    seq: int
    u: np.ndarray
    fault: int
    saturated: int
    bad_frames: int


def decode_reply(frame: bytes) -> Optional[Reply]:
    """The reply in a 37-byte frame, or None when its sync word or checksum is wrong."""
    if len(frame) != REPLY_SIZE or frame[:2] != SYNC:
        return None
    body, (crc,) = frame[2:-2], struct.unpack("<H", frame[-2:])
    if crc != _crc16(body):
        return None
    kind, seq, *rest = _REPLY.unpack(body)
    u = np.array(rest[:6], dtype=np.float32)
    return Reply(chr(kind), seq, u, rest[6], rest[7], rest[8])


def _corrupt(frame: bytes, how: str) -> bytes:
    b = bytearray(frame)
    if how == "duplicate":  # the frame twice, as after a lost reply: answered twice, one step
        return frame + frame
    if how == "sync":  # one bit of the sync word: the frame never starts
        b[0] ^= 0x01
    elif how == "flip":  # one bit of the payload (the x position's low byte)
        b[7 + 36] ^= 0x04
    elif how == "drop":  # a lost byte inside the payload
        del b[40]
    elif how == "type":  # a well-formed frame of an unknown type, with a valid checksum
        b[2] = ord("X")
        b[-2:] = struct.pack("<H", _crc16(bytes(b[2:-2])))
    else:
        raise ValueError(f"corruption must be one of {CORRUPTIONS}, got {how!r}")
    return bytes(b)


class _Link:
    """A child process (QEMU or pil_host_node) whose stdin/stdout carry the frames."""

    def __init__(self, cmd: list[str], timeout: float) -> None:
        self.timeout = timeout
        self._buf = bytearray()
        self.bad_replies = 0
        # A session of its own: Ctrl-C reaches only this process, which then stops the child.
        self.proc = subprocess.Popen(
            cmd,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            bufsize=0,
            start_new_session=True,
        )
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self._in = self.proc.stdin.fileno()
        self._out = self.proc.stdout.fileno()

    def send(self, data: bytes) -> None:
        try:
            os.write(self._in, data)
        except BrokenPipeError:
            raise PilError(f"the firmware process exited ({self._exit_text()})") from None

    def _exit_text(self) -> str:
        code = self.proc.poll()
        err = b""
        if code is not None and self.proc.stderr is not None:
            err = self.proc.stderr.read() or b""
        return f"exit status {code}: {err.decode(errors='replace').strip()}"

    def receive(self, deadline: float) -> Optional[Reply]:
        """The next valid reply, or None at the deadline (time.monotonic())."""
        while True:
            start = self._buf.find(SYNC)
            if start < 0:
                del self._buf[: max(0, len(self._buf) - 1)]
            elif len(self._buf) - start >= REPLY_SIZE:
                reply = decode_reply(bytes(self._buf[start : start + REPLY_SIZE]))
                if reply is None:  # corrupted: search again from the next byte
                    self.bad_replies += 1
                    del self._buf[: start + 1]
                    continue
                del self._buf[: start + REPLY_SIZE]
                return reply
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            ready, _, _ = select.select([self._out], [], [], left)
            if not ready:
                return None
            chunk = os.read(self._out, 4096)
            if not chunk:
                raise PilError(f"the firmware process closed its output ({self._exit_text()})")
            self._buf += chunk

    def close(self, quit_frame: Optional[bytes]) -> None:
        """Stops the child: a quit frame first (the firmware halts QEMU), then SIGTERM, SIGKILL."""
        if self.proc.poll() is None and quit_frame is not None:
            try:
                os.write(self._in, quit_frame)
                self.proc.wait(timeout=2.0)
            except (OSError, subprocess.TimeoutExpired):
                pass
        for sig in (signal.SIGTERM, signal.SIGKILL):
            if self.proc.poll() is not None:
                break
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                continue
        for f in (self.proc.stdin, self.proc.stdout, self.proc.stderr):
            if f is not None:
                f.close()


def qemu_command(image: Union[str, os.PathLike[str]]) -> list[str]:
    """The qemu-system-arm command line that boots an image with USART1 on stdin/stdout."""
    qemu = shutil.which("qemu-system-arm")
    if qemu is None:
        raise PilError("qemu-system-arm not found (apt-get install -y qemu-system-arm)")
    return [
        qemu,
        "-M",
        "netduinoplus2",
        "-display",
        "none",
        "-monitor",
        "none",
        "-serial",
        "stdio",
        "-semihosting-config",
        "enable=on,target=native",
        "-kernel",
        str(image),
    ]


# --- the closed loop -----------------------------------------------------------------------------


def _check_choice(value: str, choices: Mapping[str, int], name: str) -> None:
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}, got {value!r}")


def _steps(duration: float, dt: float, period: float) -> tuple[int, int]:
    if not (math.isfinite(duration) and duration >= 0):
        raise ValueError(f"duration must be finite and >= 0, got {duration!r}")
    if not (math.isfinite(dt) and dt > 0 and math.isfinite(period) and period > 0):
        raise ValueError(f"dt and period must be finite and > 0, got {dt!r}, {period!r}")
    ratio = period / dt
    substeps = round(ratio)
    if substeps < 1 or abs(ratio - substeps) > 1e-9 * ratio:
        raise ValueError(f"period must be a positive integer multiple of dt, got {period}, {dt}")
    return round(duration / dt), substeps


def run_pil(
    controller: str = "2+",
    trajectory: str = "pitch_loop",
    duration: float = 20.0,
    *,
    period: float = 1e-3,
    dt: float = 1e-3,
    target: str = "qemu",
    source_dir: Optional[Union[str, os.PathLike[str]]] = None,
    build_dir: Optional[Union[str, os.PathLike[str]]] = None,
    image: Optional[Union[str, os.PathLike[str]]] = None,
    limit: Optional[float] = None,
    timeout: float = 5.0,
    corrupt: Optional[Mapping[int, str]] = None,
    vehicle: Optional[_core.Vehicle] = None,
    node_args: Sequence[str] = (),
) -> PilResult:
    """Flies the simulated vehicle with the firmware in the loop, in lock-step.

    Each control period j (t = j * period): the plant's state (paper eq. 47 at t = 0) is sent
    as a navigation frame with seq = j, the firmware's wrench is read back and held while the
    plant takes ``period / dt`` RK4 steps of ``dt`` (``auvtrack.rk4_step``, double). This is the
    scenario of ``examples/firmware_loop`` and of ``auvtrack.simulate(..., control_period=
    period)``. The child process is stopped on return, on an exception and on Ctrl-C.

    Parameters
    ----------
    controller : {"1+", "2+", "1"}
        Controller 1+, 2+ or the Euler-angle baseline Controller 1 (its defaults).
    trajectory : {"helix", "pitch_loop"}
        The desired trajectory (paper eq. 48 or 49).
    duration : float
        Simulated time, s.
    period, dt : float
        Control period and integration step, s (period a multiple of dt).
    target : {"qemu", "host"}
        The Cortex-M4F image under qemu-system-arm, or the same node built for the host.
    source_dir, build_dir : path, optional
        Where the sources are (find_source_dir) and where the builds go.
    image : path, optional
        A prebuilt ELF to boot instead of building one (target "qemu" only).
    limit : float, optional
        The firmware's per-axis |u_i| limit, N and N m (none by default).
    timeout : float
        Seconds to wait for a reply. After a quarter of it without one the host sends 81 zero
        bytes, which complete a frame left short by a lost byte (the firmware then answers 'E');
        after half of it, still without a reply, it sends the frame again (its sync word was
        lost, so the firmware never saw it start); after all of it, FirmwareTimeout.
    corrupt : mapping of int to str, optional
        Control periods whose request frame is damaged on the way: "flip" (one payload bit),
        "drop" (one payload byte lost), "type" (an unknown frame type with a valid checksum) or
        "sync" (one bit of the sync word) or "duplicate" (the frame twice). A frame sent again
        goes through undamaged.
    vehicle : Vehicle, optional
        The plant (the ODIN surrogate by default).
    node_args : sequence of str
        Further arguments of pil_host_node (target "host"), e.g. ``("--mute-after", "10")``.

    Returns
    -------
    PilResult
        The run, one sample per control period. A run stops early, as ``simulate`` does, when
        the state is not finite, |V| > 1e3 or |p - p_d| > 1e4 (diverged), or when the firmware
        reports a controller fault. Link faults (bad frames) do not stop it: that period's u is 0.

    Raises
    ------
    FirmwareTimeout
        The firmware did not answer a frame within ``timeout``.
    PilError
        The image could not be built or booted, or the hello frame did not match.
    """
    _check_choice(controller, CONTROLLERS, "controller")
    _check_choice(trajectory, TRAJECTORIES, "trajectory")
    if target not in ("qemu", "host"):
        raise ValueError(f"target must be 'qemu' or 'host', got {target!r}")
    if not (math.isfinite(timeout) and timeout > 0):
        raise ValueError(f"timeout must be finite and > 0, got {timeout!r}")
    steps, substeps = _steps(duration, dt, period)
    periods = steps // substeps
    corrupt = dict(corrupt or {})
    for how in corrupt.values():
        if how not in CORRUPTIONS:
            raise ValueError(f"corruption must be one of {CORRUPTIONS}, got {how!r}")

    if target == "qemu":
        elf = (
            Path(image)
            if image is not None
            else build_firmware(
                controller,
                trajectory,
                period,
                source_dir=source_dir,
                build_dir=build_dir,
                limit=limit,
            )
        )
        cmd = qemu_command(elf)
    else:
        exe = build_host_node(source_dir=source_dir, build_dir=build_dir)
        cmd = [
            str(exe),
            "--controller",
            controller,
            "--trajectory",
            trajectory,
            "--period",
            repr(period),
        ]
        if limit is not None:
            cmd += ["--limit", repr(float(limit))]
        cmd += list(node_args)

    from . import _core, so3
    from .simulation import SimulationResult, paper_initial_state
    from .trajectories import Helix, PitchLoop
    from .vehicles import Vehicle

    plant = vehicle if vehicle is not None else Vehicle.odin()
    traj = Helix() if trajectory == "helix" else PitchLoop()
    state = paper_initial_state()
    zeros = np.zeros(6)
    n = periods + 1
    rec_t = np.zeros(n)
    rec_p, rec_V, rec_u = np.zeros((n, 3)), np.zeros((n, 6)), np.zeros((n, 6))
    rec_R, rec_pd, rec_Rd = np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3))
    rec_ep, rec_er = np.zeros(n), np.zeros(n)
    rec_fault, rec_sat = np.zeros(n, dtype=np.uint8), np.zeros(n, dtype=np.uint8)
    diverged, diverged_at, fault_name = False, None, "none"
    sent = received = link_faults = bad_frames = retransmissions = 0
    quit_frame = encode_request("Q", 0, np.eye(3), zeros[:3], zeros)
    filler = bytes(REQUEST_SIZE)

    link = _Link(cmd, timeout)
    try:
        boot = timeout + 2.0  # the emulator's start-up, then the usual reply timeout
        hello = link.receive(time.monotonic() + boot)
        if hello is None:
            raise FirmwareTimeout(
                f"no hello from the firmware within {boot:g} s of starting {cmd[0]} (is the "
                "image a PIL image? examples/pil/pil_main.cpp)"
            )
        expected = (PROTOCOL_VERSION, CONTROLLERS[controller], TRAJECTORIES[trajectory])
        if hello.kind != "H" or (hello.seq, hello.fault, hello.saturated) != expected:
            raise PilError(
                f"unexpected hello: kind {hello.kind!r}, protocol {hello.seq}, controller id "
                f"{hello.fault}, trajectory id {hello.saturated}; expected protocol, ids {expected}"
            )
        if abs(float(hello.u[0]) - period) > 1e-6 * period:
            raise PilError(f"the image runs at a period of {hello.u[0]} s, not {period} s")
        wall0 = time.monotonic()
        k = 0
        for j in range(n):
            t = j * substeps * dt
            clean = encode_request("N", j, state.R, state.p, state.V)
            frame = _corrupt(clean, corrupt[j]) if j in corrupt else clean
            link.send(frame)
            sent += 1
            start = time.monotonic()
            stage = 0  # 0: waiting, 1: the filler was sent, 2: the frame was sent again
            while True:
                reply = link.receive(start + timeout * (0.25, 0.5, 1.0)[stage])
                if reply is None:
                    if stage == 2:
                        raise FirmwareTimeout(
                            f"the firmware stopped answering: no reply to frame {j} (t = {t:g} s) "
                            f"within {timeout:g} s"
                        )
                    if stage == 0:
                        link.send(filler)  # completes a frame left short by a lost byte
                    else:
                        link.send(clean)  # the frame's sync word was lost: send it again
                        retransmissions += 1
                    stage += 1
                    continue
                received += 1
                if reply.kind == "E" or (reply.kind == "U" and reply.seq == j):
                    break
            bad_frames = reply.bad_frames
            u = reply.u.astype(np.float64)
            ref = traj.at(t)
            rec_t[j], rec_p[j], rec_R[j], rec_V[j] = t, state.p, state.R, state.V
            rec_u[j], rec_pd[j], rec_Rd[j] = u, ref.p, ref.R
            rec_ep[j] = float(np.linalg.norm(state.p - ref.p))
            rec_er[j] = so3.angle_between(ref.R, state.R)
            rec_fault[j], rec_sat[j] = reply.fault, reply.saturated
            k = j + 1
            if reply.kind == "E":
                link_faults += 1
            elif reply.fault != 0:
                diverged, diverged_at = True, t
                fault_name = _FAULT_NAMES.get(reply.fault, f"fault {reply.fault}")
                break
            if not _healthy(state, rec_ep[j]):
                diverged, diverged_at = True, t
                break
            for s in range(substeps):
                if j * substeps + s >= steps:
                    break
                state = _core.rk4_step(plant, state, u, dt)
            if j + 1 < n and not _healthy(state, 0.0):
                # Record the non-finite or absurd state as the last sample, as simulate stops.
                diverged, diverged_at = True, (j + 1) * substeps * dt
                break
        wall = time.monotonic() - wall0
    finally:
        link.close(quit_frame)

    result = SimulationResult(
        t=rec_t[:k],
        p=rec_p[:k],
        R=rec_R[:k],
        V=rec_V[:k],
        u=rec_u[:k],
        p_d=rec_pd[:k],
        R_d=rec_Rd[:k],
        position_error=rec_ep[:k],
        rotation_error=rec_er[:k],
        diverged=diverged,
        diverged_at=diverged_at,
        fault=fault_name,
        dt=dt,
        control_period=period,
    )
    return PilResult(
        result=result,
        fault=rec_fault[:k],
        saturated=rec_sat[:k],
        frames_sent=sent,
        frames_received=received,
        bad_frames=bad_frames,
        link_faults=link_faults,
        wall_time=wall,
        target=target,
        controller=controller,
        trajectory=trajectory,
        retransmissions=retransmissions,
        info={"command": cmd, "bad_replies": link.bad_replies},
    )


def _healthy(state: _core.State, position_error: float) -> bool:
    V = np.asarray(state.V)
    p, R = np.asarray(state.p), np.asarray(state.R)
    finite = bool(np.all(np.isfinite(V)) and np.all(np.isfinite(p)) and np.all(np.isfinite(R)))
    return finite and float(np.linalg.norm(V)) <= 1e3 and position_error <= 1e4


# --- results and CLI -----------------------------------------------------------------------------


def save_result(
    run: PilResult, out_dir: Union[str, os.PathLike[str]], plots: bool = True
) -> list[Path]:
    """Writes ``pil.npz`` (the samples, fault and saturation bytes, link counters), ``summary.txt``
    and, with ``plots``, ``pil_errors.png`` and ``pil_u.png`` (matplotlib's Agg backend).

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    r = run.result
    npz = out / "pil.npz"
    safe_io.savez(
        npz,
        t=r.t,
        p=r.p,
        R=r.R,
        V=r.V,
        u=r.u,
        p_d=r.p_d,
        R_d=r.R_d,
        position_error=r.position_error,
        rotation_error=r.rotation_error,
        fault=run.fault,
        saturated=run.saturated,
        diverged=r.diverged,
        diverged_at=np.nan if r.diverged_at is None else r.diverged_at,
        dt=r.dt,
        control_period=r.control_period,
        frames_sent=run.frames_sent,
        frames_received=run.frames_received,
        bad_frames=run.bad_frames,
        link_faults=run.link_faults,
        retransmissions=run.retransmissions,
        wall_time=run.wall_time,
    )
    written = [npz]
    summary = out / "summary.txt"
    safe_io.write_text(summary, "".join(f"{k}: {v}\n" for k, v in run.summary().items()))
    written.append(summary)
    if plots and len(r.t):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from .plotting import plot_error_panels, save_figure

        label = f"Controller {run.controller} ({run.target})"
        fig = plot_error_panels({label: r}, title=f"PIL, {run.trajectory}", logy=True)
        written.append(Path(save_figure(fig, out / "pil_errors.png")))
        plt.close(fig)
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        axes[0].plot(r.t, r.u[:, :3])
        axes[0].set_ylabel("force (N)")
        axes[0].legend(["u1", "u2", "u3"], loc="upper right")
        axes[1].plot(r.t, r.u[:, 3:])
        axes[1].set_ylabel("torque (N m)")
        axes[1].legend(["u4", "u5", "u6"], loc="upper right")
        axes[1].set_xlabel("t (s)")
        axes[0].set_title(f"PIL wrench, {label}, {run.trajectory}")
        written.append(Path(save_figure(fig, out / "pil_u.png")))
        plt.close(fig)
    return written


def add_subparser(subparsers: Any) -> argparse.ArgumentParser:
    """Registers ``auvtrack pil`` on the sub-command parsers of the CLI.

    Returns
    -------
    argparse.ArgumentParser
        The ``pil`` parser; its ``func`` default is :func:`main`'s handler.
    """
    p = subparsers.add_parser(
        "pil",
        help="processor in the loop: the Cortex-M4F firmware in QEMU flies the simulated vehicle",
        description="Boot the Cortex-M4F PIL image on qemu-system-arm -M netduinoplus2 and fly "
        "the simulated vehicle with it in lock-step over the emulated UART (the documentation's "
        "Embedded page).",
    )
    p.add_argument("--controller", choices=list(CONTROLLERS), default="2+")
    p.add_argument("--trajectory", choices=list(TRAJECTORIES), default="pitch_loop")
    p.add_argument("--duration", type=float, default=20.0, help="simulated time, s (default 20)")
    p.add_argument("--period", type=float, default=1e-3, help="control period, s (default 1e-3)")
    p.add_argument(
        "--dt", type=float, default=1e-3, help="plant integration step, s (default 1e-3)"
    )
    p.add_argument("--target", choices=("qemu", "host"), default="qemu")
    p.add_argument("--limit", type=float, default=None, help="per-axis |u_i| limit (N, N m)")
    p.add_argument("--timeout", type=float, default=5.0, help="reply timeout, s (default 5)")
    p.add_argument("--source", default=None, help="the auvtrack source tree (default: found)")
    p.add_argument("--image", default=None, help="a prebuilt PIL ELF to boot")
    p.add_argument("--out", default="results/pil", help="output directory (default results/pil)")
    p.add_argument(
        "--force",
        action="store_true",
        help="write into a --out directory that already holds files (the files written are "
        "replaced; without --force such a directory is refused)",
    )
    p.add_argument("--no-plots", action="store_true", help="write the npz and summary only")
    p.set_defaults(func=_command)
    return p


def _command(args: argparse.Namespace) -> int:
    # The output directory is checked (and created) before the image is built and booted.
    try:
        safe_io.prepare_output_dir(args.out, force=args.force, what="--out")
    except ValueError as e:
        print(f"auvtrack pil: error: {e}", file=sys.stderr)
        return 2
    try:
        run = run_pil(
            args.controller,
            args.trajectory,
            args.duration,
            period=args.period,
            dt=args.dt,
            target=args.target,
            source_dir=args.source,
            image=args.image,
            limit=args.limit,
            timeout=args.timeout,
        )
    except KeyboardInterrupt:
        print("auvtrack pil: interrupted; the firmware process was stopped", file=sys.stderr)
        return 130
    except (PilError, ValueError) as e:
        print(f"auvtrack pil: error: {e}", file=sys.stderr)
        return 1
    try:
        files = save_result(run, args.out, plots=not args.no_plots)
    except OSError as e:
        print(f"auvtrack pil: error: cannot write to {args.out!r}: {e}", file=sys.stderr)
        return 1
    for key, value in run.summary().items():
        print(f"{key}: {value}")
    print("wrote " + ", ".join(str(f) for f in files))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m auvtrack.pil [options]``: the ``auvtrack pil`` command on its own."""
    parser = argparse.ArgumentParser(prog="auvtrack pil")
    sub = parser.add_subparsers(dest="command")
    add_subparser(sub)
    args = parser.parse_args(["pil", *(argv if argv is not None else sys.argv[1:])])
    return int(args.func(args))


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
