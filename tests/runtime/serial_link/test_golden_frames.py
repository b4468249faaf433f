"""The firmware (C++, firmware/src) and the host (Python) speak the same bytes.

``firmware/test/golden_frames.json`` lists frames both sides must produce. The Python side is
checked here always; the C++ side is compiled with g++ from ``firmware/test/host_check.cpp``
(the firmware's own protocol.h and device_logic.h, built for the PC) and must encode the same
frames, parse them (and a stream of garbage, corrupted and cut frames) into the same fields,
and, driven by one script of frames and ticks, send the same STATE bytes as the emulator's
:class:`~teleoplab.runtime.serial_link.firmware.DeviceFirmware`. Without g++ the C++ half is
skipped, saying so (on CI, ``CI=true``, it fails instead: ``.ci/run`` installs g++).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from dataclasses import astuple
from pathlib import Path

import pytest

from teleoplab.runtime.serial_link.firmware import TICK_US, DeviceFirmware
from teleoplab.runtime.serial_link.protocol import (
    Command,
    Frame,
    FrameParser,
    Hello,
    HelloAck,
    Message,
    Release,
    State,
    Status,
    decode,
    encode,
)

ROOT = Path(__file__).resolve().parents[3]
FIRMWARE = ROOT / "firmware"
GOLDEN = json.loads((FIRMWARE / "test" / "golden_frames.json").read_text())["frames"]
KINDS: dict[str, type] = {
    "hello": Hello,
    "ack": HelloAck,
    "cmd": Command,
    "state": State,
    "release": Release,
}
IDS = [g["name"] for g in GOLDEN]


def message(golden: dict[str, object]) -> Message:
    return KINDS[str(golden["kind"])](*golden["fields"])  # type: ignore[no-any-return, misc]


@pytest.mark.parametrize("golden", GOLDEN, ids=IDS)
def test_python_encodes_and_decodes_the_golden_frames(golden: dict[str, object]) -> None:
    m = message(golden)
    assert encode(int(golden["seq"]), m).hex() == golden["hex"]  # type: ignore[call-overload]
    assert decode(bytes.fromhex(str(golden["hex"]))) == Frame(int(golden["seq"]), m)  # type: ignore[call-overload]


@pytest.fixture(scope="module")
def host_check(tmp_path_factory: pytest.TempPathFactory) -> Path:
    gxx = shutil.which("g++")
    if gxx is None:
        if os.environ.get("CI") == "true":
            pytest.fail("no g++ on CI: .ci/run installs it; the firmware must be checked there")
        pytest.skip("no g++ on this machine: the firmware's C++ side is not checked here")
    exe = tmp_path_factory.mktemp("fw") / "host_check"
    src = FIRMWARE / "test" / "host_check.cpp"
    cmd = [gxx, "-std=c++17", "-O2", "-Wall", "-Werror", "-I", str(FIRMWARE / "src"), str(src)]
    subprocess.run([*cmd, "-o", str(exe)], check=True, capture_output=True, timeout=300)
    return exe


def ask(exe: Path, lines: list[str]) -> list[str]:
    done = subprocess.run(
        [str(exe)], input="\n".join(lines) + "\n", capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


@pytest.mark.slow  # compiles the firmware's headers with g++ (seconds)
def test_cpp_encodes_the_golden_frames(host_check: Path) -> None:
    lines = [f"enc {g['kind']} {g['seq']} {' '.join(map(str, g['fields']))}" for g in GOLDEN]
    assert ask(host_check, lines) == [g["hex"] for g in GOLDEN]


@pytest.mark.slow  # compiles the firmware's headers with g++ (seconds)
def test_cpp_parses_a_damaged_stream_as_python_does(host_check: Path) -> None:
    """The golden frames between garbage, one corrupted, one cut short: both parsers find
    the same frames and count the same CRC errors."""
    frames = [bytes.fromhex(g["hex"]) for g in GOLDEN]
    bad = bytearray(frames[2])
    bad[8] ^= 0x40
    stream = b"\x00\xa5\x13" + frames[0] + b"junk" + bytes(bad) + frames[4][:9] + b"".join(frames)
    parser = FrameParser()
    found = parser.feed(stream)
    expected = [
        f"frame {FRAME_TYPES[type(f.message)]} {f.seq}"
        + "".join(
            f" {v}" for v in astuple(f.message) if not isinstance(f.message, HelloAck | Release)
        )
        for f in found
    ]
    out = ask(host_check, [f"parse {stream.hex()}"])
    # the C++ test harness prints no fields for HELLO_ACK and RELEASE
    assert out[:-1] == expected
    assert out[-1] == f"end {parser.crc_errors} {parser.malformed}"
    assert parser.crc_errors >= 2 and len(found) == len(GOLDEN) + 1


FRAME_TYPES = {Hello: 1, Command: 2, Release: 3, HelloAck: 0x81, State: 0x82}


def script() -> list[tuple[str, ...]]:
    """A session on the device logic: handshake, commands in and out of range, a held peak,
    an old command, a bad frame, host silence, a fault, a new handshake, a release."""
    steps: list[tuple[str, ...]] = [("fw", encode(0, Hello()).hex(), "0")]
    seq, now = 1, 0
    demands = [(500, 1000, -1000), (9000, 9000, -9000), (-200, 6700, 6700)]
    for k in range(3000):  # 3 s: the 6.7 N peak runs into its I²t budget
        now = k * TICK_US
        torque, thumb, index = demands[min(k // 1000, 2)]
        steps.append(("fw", encode(seq, Command(torque, thumb, index, 20)).hex(), str(now)))
        seq += 1
        if k == 1500:
            steps.append(("fw", encode(seq - 5, Command(0, 0, 0, 20)).hex(), str(now)))
            bad = bytearray(encode(seq, Command(1, 1, 1, 20)))
            bad[7] ^= 1
            steps.append(("fw", bytes(bad).hex(), str(now)))
        steps.append(("fw-tick", str(now)))
        if k % 97 == 0 or k > 2990:
            steps.append(("fw-state", "0", str(now), str(k - 1000)))
    for k in range(1, 40):  # host silence past the 20 ms deadline
        steps += [
            ("fw-tick", str(now + k * TICK_US)),
            ("fw-state", "0", str(now + k * TICK_US), "7"),
        ]
    now += 40 * TICK_US
    steps.append(("fw", encode(seq, Command(100, 100, 100, 20)).hex(), str(now)))
    steps += [("fw-fault", str(int(Status.FAULT_ENCODER))), ("fw-state", "0", str(now), "8")]
    steps += [("fw", encode(seq + 1, Hello()).hex(), str(now)), ("fw-state", "0", str(now), "9")]
    steps.append(("fw", encode(seq + 2, Command(100, 100, 100, 0)).hex(), str(now)))
    steps += [("fw-tick", str(now + 25 * TICK_US)), ("fw-state", "0", str(now), "10")]
    steps += [("fw", encode(seq + 3, Release()).hex(), str(now)), ("fw-state", "0", str(now), "11")]
    return steps


def run_python(steps: list[tuple[str, ...]]) -> list[str]:
    fw, parser, out = DeviceFirmware(), FrameParser(), []
    for op, *args in steps:
        if op == "fw":
            before = parser.crc_errors
            frames = parser.feed(bytes.fromhex(args[0]))
            for _ in range(parser.crc_errors - before):
                fw.on_crc_error()
            acks = [fw.on_frame(f, int(args[1])) for f in frames]
            out.append("".join(encode(0, a).hex() for a in acks if a is not None))
        elif op == "fw-tick":
            fw.tick(int(args[0]))
            out.append("")
        elif op == "fw-fault":
            fw.inject_fault(Status(int(args[0])))
            out.append("")
        else:
            out.append(encode(int(args[0]), fw.state(int(args[1]), int(args[2]))).hex())
    return out


@pytest.mark.slow  # compiles the firmware's headers with g++ (seconds)
def test_cpp_device_logic_sends_what_the_emulator_sends(host_check: Path) -> None:
    steps = script()
    python = run_python(steps)
    cpp = ask(host_check, [" ".join(s) for s in steps])
    states = [decode(bytes.fromhex(s)).message for s in python if s.startswith("a55a82")]
    seen = Status(0)
    for state in states:
        assert isinstance(state, State)
        seen |= Status(state.status)
    exercised = Status.MOTOR_CLIPPED | Status.THUMB_CLIPPED | Status.WATCHDOG
    exercised |= Status.RX_CRC_ERROR | Status.RX_OUT_OF_ORDER | Status.FAULT_ENCODER
    assert exercised in seen, seen  # the script exercises the logic
    held = [s.index_mn for s in states if isinstance(s, State) and 0 < s.index_mn < 6700]
    assert held and min(held) < 6000  # the I²t budget ran out and cut the 6.7 N peak
    first = next((i for i, (a, b) in enumerate(zip(python, cpp, strict=True)) if a != b), None)
    assert first is None, (steps[first], python[first], cpp[first])
