"""Processor in the loop (auvtrack.pil): the Cortex-M4F image in QEMU flies the simulated vehicle.

The image (examples/pil/pil_main.cpp: firmware_loop's control task, float, arm-none-eabi-g++
-O2) runs on qemu-system-arm -M netduinoplus2 and exchanges frames with the host over USART1.
The plant is auvtrack.rk4_step in double. The checks:

- over the paper's pitch loop (eq. 49, 20 s, past the -90 deg crossing at 5 pi s) Controllers
  1+ and 2+ converge in the emulator, and the run equals (a) the same node built for the host,
  under the same double plant, to within float rounding, and (b) examples/firmware_loop
  ``--scalar float`` (float plant) to within the float plant's own rounding;
- the Euler-angle baseline (Controller 1) built for the target diverges at the crossing;
- corrupted and lost bytes give exactly one faulted period each (u = 0) and the loop recovers;
  a frame whose sync word is damaged is sent again;
- a firmware that stops answering raises FirmwareTimeout, and the emulator is stopped, also on
  Ctrl-C.

Control rate: the emulated UART moves 150 to 340 frames per second on a shared 2-core machine
(QEMU hands the USART one byte per main-loop iteration), so the 20 s runs use a 20 ms control
period (1001 frames, 3 to 7 s each on the shared development machine; the closed loop converges
the same, see docs/embedded.md) and the 1 kHz rate is checked on a 1 s run (1001 frames).
Tolerances (measured figures in docs/embedded.md):
- PIL vs host node, same plant: max |dp| <= 2e-6 m (4 float ulps at |p| ~ 5 m; measured 2.4e-7)
  and max |du| <= 1e-5 max |u| (about 80 ulps; measured 1.0e-6). The two builds run the same
  float code; they differ in the order and contraction of float operations (the M4's vfma.f32)
  and in libm (newlib vs glibc sinf, atan2f), a few ulps per period, which the converging loop
  does not amplify.
  For 2+ this holds while no sign decision of RISE's Sgn(e) differs: at a zero crossing of e_i
  rounding can pick the other sign for one period, and the integral of beta Sgn(e) keeps an
  offset of 2 beta T (at 1 kHz over 20 s this happens at t = 13.82 s: 4.8e-5 m, 1 % of max |u|;
  docs/embedded.md). The 20 ms runs here have no such crossing, and they are deterministic.
- PIL vs firmware_loop --scalar float: max |dp| <= 1e-4 m and max |du| <= 1e-3 max |u| (measured
  2.5e-5 m and 9.3e-5): the float plant's rounding dominates, as the host node shows (it is as far
  from firmware_loop float as the PIL run is).
"""

from __future__ import annotations

import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
HAVE_QEMU = shutil.which("qemu-system-arm") is not None
HAVE_ARM_GCC = shutil.which("arm-none-eabi-g++") is not None
HAVE_GXX = shutil.which("g++") is not None

pytestmark = [
    pytest.mark.embedded,
    pytest.mark.pil,
    pytest.mark.skipif(
        not (HAVE_QEMU and HAVE_ARM_GCC and HAVE_GXX),
        reason="needs qemu-system-arm, arm-none-eabi-g++ and g++ (apt-get install "
        "qemu-system-arm gcc-arm-none-eabi libnewlib-arm-none-eabi "
        "libstdc++-arm-none-eabi-newlib g++; make test-pil does)",
    ),
]

pil = pytest.importorskip("auvtrack.pil")

PERIOD = 0.02  # s: 50 Hz, see the module docstring
DURATION = 20.0  # s: past the -90 deg crossing of the pitch loop at 5 pi = 15.7 s
CROSSING = 5 * math.pi


@pytest.fixture(scope="module")
def build_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("pil")


@pytest.fixture(scope="module")
def firmware_loop_float(build_dir: Path) -> Path:
    """examples/firmware_loop's host demo (host_main.cpp), built directly with g++."""
    exe = build_dir / "firmware_loop"
    cmd = [
        "g++",
        "-std=c++17",
        "-O2",
        "-Wno-array-bounds",
        f"-I{ROOT / 'cpp' / 'include'}",
        "-isystem",
        "/usr/include/eigen3",
        f"-I{ROOT / 'examples' / 'firmware_loop'}",
        str(ROOT / "examples" / "firmware_loop" / "host_main.cpp"),
        "-o",
        str(exe),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return exe


def _run(controller: str, duration: float, target: str, build_dir: Path, **kw: object):
    return pil.run_pil(
        controller,
        "pitch_loop",
        duration,
        period=kw.pop("period", PERIOD),
        target=target,
        source_dir=ROOT,
        build_dir=build_dir,
        **kw,
    )


def _firmware_loop(exe: Path, controller: str, duration: float, period: float) -> np.ndarray:
    out = subprocess.run(
        [str(exe), "--controller", controller, "--trajectory", "pitch_loop", "--scalar", "float"]
        + ["--duration", repr(duration), "--period", repr(period), "--dt", "0.001", "--every", "1"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    rows = [line.split(",") for line in out.splitlines() if line and line[0] not in "#t"]
    return np.array(rows, dtype=float)


def test_frame_format() -> None:
    # CRC-16/CCITT-FALSE check value, and the sizes docs/embedded.md gives.
    assert pil._crc16(b"123456789") == 0x29B1
    frame = pil.encode_request("N", 7, np.eye(3), np.array([5.0, 0, 0]), np.zeros(6))
    assert len(frame) == pil.REQUEST_SIZE == 81 and frame[:2] == b"\xa5\x5a"
    assert pil.decode_reply(bytes(pil.REPLY_SIZE)) is None
    for how in pil.CORRUPTIONS:
        bad = pil._corrupt(frame, how)
        assert bad != frame


@pytest.mark.parametrize("controller", ["1+", "2+"])
def test_pitch_loop_in_the_emulator(controller: str, build_dir: Path, firmware_loop_float: Path):
    qemu = _run(controller, DURATION, "qemu", build_dir)
    r = qemu.result
    print(controller, qemu.summary())
    # The whole pitch loop, past the -90 deg crossing, with no fault and no bad frame.
    assert not r.diverged and r.t[-1] == pytest.approx(DURATION) and r.t[-1] > CROSSING + 4
    assert qemu.frames_sent == qemu.frames_received == len(r.t) == 1001
    assert qemu.bad_frames == 0 and not np.any(qemu.fault)
    # Converged: millimetres and well under 0.01 rad.
    assert r.position_error[-1] < 5e-3
    assert r.rotation_error[-1] < 5e-3
    assert np.max(r.position_error[r.t > CROSSING]) < 0.05

    # (a) the same node built for the host, same double plant: float rounding only.
    host = _run(controller, DURATION, "host", build_dir)
    umax = np.max(np.abs(host.result.u))
    assert np.max(np.abs(r.p - host.result.p)) <= 2e-6
    assert np.max(np.abs(r.u - host.result.u)) <= 1e-5 * umax
    # The first periods agree bit for bit: the link carries the state and the wrench exactly.
    assert np.array_equal(r.u[:2], host.result.u[:2])

    # (b) examples/firmware_loop --scalar float: float plant as well.
    rows = _firmware_loop(firmware_loop_float, controller, DURATION, PERIOD)
    assert rows.shape == (1001, 12)
    np.testing.assert_allclose(rows[:, 0], r.t, rtol=0, atol=1e-5)
    assert np.max(np.abs(r.p - rows[:, 1:4])) <= 1e-4
    assert np.max(np.abs(r.u - rows[:, 4:10])) <= 1e-3 * umax


def test_euler_baseline_diverges_at_the_crossing(build_dir: Path) -> None:
    run = _run("1", DURATION, "qemu", build_dir)
    r = run.result
    print(run.summary())
    assert r.diverged and r.diverged_at is not None
    assert CROSSING < r.diverged_at < CROSSING + 2.0
    # Either the firmware's own check sees |cos(pitch)| vanish in a sample and faults, or (at
    # this period the samples straddle the narrow band) u blows up and the state runs away;
    # simulate() in double diverges at 15.8 s for this period.
    assert r.fault == "euler_singularity" or np.max(np.abs(r.u)) > 1e4
    # It tracked until the crossing: the blow-up is the Euler singularity, not a broken link.
    assert np.max(r.position_error[(r.t > CROSSING - 2) & (r.t < CROSSING - 0.5)]) < 0.05
    assert run.bad_frames == 0


def test_1khz_pil_matches_host(build_dir: Path) -> None:
    qemu = _run("2+", 1.0, "qemu", build_dir, period=1e-3)
    host = _run("2+", 1.0, "host", build_dir, period=1e-3)
    print(qemu.summary())
    assert qemu.frames_received == len(qemu.result.t) == 1001
    assert not np.any(qemu.fault)
    assert np.max(np.abs(qemu.result.p - host.result.p)) <= 2e-6
    assert np.max(np.abs(qemu.result.u - host.result.u)) <= 1e-5 * np.max(np.abs(host.result.u))


CORRUPT = {30: "flip", 60: "drop", 90: "type", 120: "sync", 10: "duplicate"}
REASON = {"flip": 0x81, "drop": 0x81, "type": 0x82}  # LINK_FAULT | checksum, LINK_FAULT | type
FAULTED = [30, 60, 90]  # a damaged sync word (120) is not a frame: the host sends it again


def test_corrupted_frames_fault_and_recover(build_dir: Path) -> None:
    clean = _run("2+", 3.0, "qemu", build_dir)
    bad = _run("2+", 3.0, "qemu", build_dir, corrupt=CORRUPT, timeout=2.0)
    twin = _run("2+", 3.0, "host", build_dir, corrupt=CORRUPT, timeout=2.0)
    # Exactly the damaged frames fault, with the reason, and their u is 0.
    faulted = np.flatnonzero(bad.fault)
    assert list(faulted) == FAULTED
    assert [int(bad.fault[j]) for j in faulted] == [REASON[CORRUPT[j]] for j in faulted]
    assert np.all(bad.result.u[faulted] == 0)
    assert bad.bad_frames == bad.link_faults == len(FAULTED)
    # The frame whose sync word was damaged never started: no reply, the filler completes
    # nothing, and the frame sent again is answered normally.
    assert bad.retransmissions == 1 and clean.retransmissions == 0
    assert bad.frames_received == clean.frames_received + 1  # the duplicate's second reply
    assert bad.fault[120] == 0 and np.any(bad.result.u[120] != 0)
    # Recovery: every later frame is answered normally and the run still converges.
    assert len(bad.result.t) == 151 and not bad.result.diverged
    assert np.all(bad.fault[faulted + 1] == 0)
    assert np.all(np.any(bad.result.u[faulted + 1] != 0, axis=1))
    assert bad.result.position_error[-1] < 1.05 * clean.result.position_error[-1] + 1e-3
    # Before the first damaged frame the run is the clean one, bit for bit (deterministic); the
    # frame sent twice (10) was answered twice and stepped the controller once.
    assert np.array_equal(bad.result.u[:30], clean.result.u[:30])
    assert not np.array_equal(bad.result.u[31:], clean.result.u[31:])
    # The host build of the node handles the same damage the same way.
    assert np.array_equal(twin.fault, bad.fault)
    assert np.max(np.abs(twin.result.u - bad.result.u)) <= 1e-5 * np.max(np.abs(twin.result.u))


def _processes_running(image: str) -> list[int]:
    """The qemu-system-arm processes booted with this image."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                argv = (entry / "cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if argv[0].endswith(b"qemu-system-arm") and image.encode() in argv:
                pids.append(int(entry.name))
    return pids


def test_firmware_that_stops_answering(build_dir: Path, tmp_path: Path) -> None:
    pil.build_host_node(source_dir=ROOT, build_dir=build_dir)  # not part of the timed wait
    start = time.monotonic()
    with pytest.raises(pil.FirmwareTimeout, match=r"stopped answering: no reply to frame 20 "):
        _run("2+", 3.0, "host", build_dir, timeout=0.5, node_args=("--mute-after", "20"))
    assert time.monotonic() - start < 5.0
    # An image that boots but never says hello: a clear error, and the emulator is gone after.
    source = tmp_path / "silent.cpp"
    source.write_text(
        'extern "C" void SysTick_Handler() {}\n'
        'extern "C" [[noreturn]] void firmware_main() { for (;;) __asm volatile("wfi"); }\n'
    )
    image = tmp_path / "silent.elf"
    fw = ROOT / "examples" / "firmware_loop"
    subprocess.run(
        ["arm-none-eabi-g++", *pil.ARM_FLAGS, f"-T{fw / 'cortex_m4f.ld'}", str(source)]
        + [str(fw / "startup_cortex_m4f.cpp"), "-o", str(image)],
        check=True,
    )
    with pytest.raises(pil.FirmwareTimeout, match="no hello"):
        _run("2+", 1.0, "qemu", build_dir, image=image, timeout=1.0)
    assert _processes_running(str(image)) == []


def test_cli_writes_result_and_stops_qemu_on_ctrl_c(build_dir: Path, tmp_path: Path) -> None:
    image = tmp_path / "pil_2plus.elf"
    shutil.copy(pil.build_firmware("2+", "pitch_loop", PERIOD, build_dir=build_dir), image)
    base = [sys.executable, "-m", "auvtrack.pil", "--controller", "2+", "--period", str(PERIOD)]
    base += ["--image", str(image), "--source", str(ROOT)]
    out = tmp_path / "out"
    done = subprocess.run(
        [*base, "--duration", "1", "--out", str(out)], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "frames_received: 51" in done.stdout
    with np.load(out / "pil.npz") as z:
        assert z["u"].shape == (51, 6) and int(z["frames_received"]) == 51
    assert (out / "pil_errors.png").stat().st_size > 0 and (out / "pil_u.png").is_file()
    assert _processes_running(str(image)) == []

    # Ctrl-C in the middle of a long run: exit status 130, QEMU stopped.
    proc = subprocess.Popen(
        [*base, "--duration", "60", "--out", str(tmp_path / "int")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # As from a terminal: a pytest started in the background inherits SIGINT ignored.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 20
    while not _processes_running(str(image)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _processes_running(str(image)), "QEMU did not start"
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=20)
    assert proc.returncode == 130 and "interrupted" in stderr
    assert _processes_running(str(image)) == []


@pytest.mark.skipif(os.environ.get("AUVTRACK_PIL_LONG") != "1", reason="AUVTRACK_PIL_LONG=1 only")
def test_pitch_loop_at_1khz_full_length(build_dir: Path) -> None:
    # The closing figures of docs/embedded.md: the pitch loop at 1 kHz (about a minute of wall).
    run = _run("2+", DURATION, "qemu", build_dir, period=1e-3)
    print(run.summary())
    assert not run.result.diverged and run.result.position_error[-1] < 5e-3
