"""Process settings for a wall-clock loop: no garbage-collector pauses, locked memory, optional
real-time priority, and a core of its own that never halts.

CPython's cyclic garbage collector can pause the loop for milliseconds at unpredictable ticks;
the loop's objects are freed by reference counting, so it is switched off for the run (what
survives is collected afterwards). ``mlockall`` keeps every page resident, so no tick waits
for a page fault. With ``priority`` the calling thread runs under ``SCHED_FIFO`` (Linux; needs
root or CAP_SYS_NICE), so other processes on the machine cannot preempt it — how a lab
machine would run the teleoperator. Threads inherit the policy when they are created, so
devices connected inside the context (liblsl's receiving threads) run under it too. With
``cpu`` the calling thread is pinned to that core and the process's other threads (liblsl's,
the log writer's, the watchdog) to the remaining ones, so nothing of the process competes
with the loop for its core or wakes it cold. Without permission it says so and carries on.
Nested use keeps the outer settings.

The loop's CPU polls instead of halting when idle, by a PM QoS resume-latency request of 0
(``n/a``) on that CPU (the kernel's ``Documentation/power/pm_qos_interface.rst``); unpinned,
every CPU does, by a 0 µs request on ``/dev/cpu_dma_latency`` as cyclictest does. On bare metal
a halted core wakes from a deep C-state tens of µs late; in a virtual machine a halted vCPU
exits to the host, which may run something else there and deliver the loop's timer
milliseconds late. On this 2-vCPU KVM guest (cpuidle ``haltpoll``, guest halt polling off)
polling cut the runtime's late ticks from 59–106 to 13–25 per minute. Only the loop's core
polls, because a polling vCPU is a busy one to the host: with both polling, one vCPU or the
other was descheduled for 2–4 ms 0.3–0.5 times a second, each time ending at the same phase of
a 100 ms cycle — what a host's CPU allowance per 100 ms period (Linux's CFS bandwidth control)
does to a guest that uses it up — and with the loop's core alone polling it all but stopped
(docs/benchmarks.md, "The host's 100 ms periods"). The machine-wide request lasts as long as
its file stays open; the per-CPU one is a sysfs setting, so a small guardian process puts it
back if this one is killed.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import gc
import os
import struct
import subprocess
import sys
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext

_MCL_CURRENT, _MCL_FUTURE = 1, 2  # <sys/mman.h>
_CPU_LATENCY_QOS = "/dev/cpu_dma_latency"
_CPU_RESUME_LATENCY = "/sys/devices/system/cpu/cpu{cpu}/power/pm_qos_resume_latency_us"
_held_awake: tuple[int, ...] = ()  # the CPUs this process holds out of halt now
#: The kernel name of a pinned loop thread (``ps -L``, ``top -H``): how sessions find the
#: cores other sessions' loops hold.
LOOP_THREAD_NAME = "teleoplab-loop"


@contextmanager
def realtime_process(
    priority: int | None = None,
    *,
    cpu: int | None = None,
    lock_memory: bool = True,
    poll_idle: bool | int = True,
) -> Iterator[bool]:
    """Yield whether real-time priority was obtained (or was already in force).
    ``poll_idle``: hold CPUs out of halt for the context (see the module's docstring): True,
    the loop's core ``cpu`` if it is pinned here, else every CPU; a CPU number, that one (the
    loop's core, pinned later by :func:`pinned`); False, none."""
    gc.collect()
    gc.freeze()
    was_enabled = gc.isenabled()
    gc.disable()
    already = _is_fifo()
    previous = _raise_priority(priority) if priority and not already else None
    locked = lock_memory and _mlockall()
    awake = nullcontext() if poll_idle is False else cpus_awake(_awake_cpu(poll_idle, cpu))
    try:
        with awake, pinned(cpu):
            yield already or previous is not None
    finally:
        if locked:
            _libc().munlockall()
        if previous is not None:
            os.sched_setscheduler(0, *previous)
        if was_enabled:
            gc.enable()
        gc.unfreeze()


def _awake_cpu(poll_idle: bool | int, cpu: int | None) -> int | None:
    """The CPU to hold out of halt (None: every CPU) for ``realtime_process``'s arguments."""
    return cpu if poll_idle is True else int(poll_idle)


@contextmanager
def pinned(cpu: int | None) -> Iterator[None]:
    """The calling thread on ``cpu`` and the process's other threads (those alive now) on the
    other CPUs, for the context; nothing if ``cpu`` is None."""
    affinity = pin_loop_thread(cpu) if cpu is not None else None
    name = _rename_thread(LOOP_THREAD_NAME) if affinity is not None else None
    try:
        yield
    finally:
        if name is not None:
            _rename_thread(name)
        if affinity is not None:
            _restore_affinity(affinity)


def _rename_thread(name: str) -> str | None:
    """Set the calling thread's kernel name (``comm``, 15 bytes); return the old one."""
    path = f"/proc/self/task/{_thread_id()}/comm"
    try:
        with open(path) as f:
            old = f.read().strip()
        with open(path, "w") as f:
            f.write(name[:15])
    except OSError:
        return None
    return old


def free_cpu() -> int | None:
    """The last allowed CPU that no other teleoplab loop holds (a thread named
    :data:`LOOP_THREAD_NAME`, which :func:`pinned` gives the loop), or the last one if all
    are held; None on a single-CPU machine. Two loops of one priority on one core wait for
    each other."""
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) < 2:
        return None
    held = _held_cpus()
    free = [c for c in cpus if c not in held]
    return free[-1] if free else cpus[-1]


def _held_cpus() -> set[int]:
    held: set[int] = set()
    me = os.getpid()
    for pid in (p for p in os.listdir("/proc") if p.isdigit() and int(p) != me):
        try:
            for tid in os.listdir(f"/proc/{pid}/task"):
                with open(f"/proc/{pid}/task/{tid}/comm") as f:
                    if f.read().strip() == LOOP_THREAD_NAME:
                        held |= os.sched_getaffinity(int(tid))
        except OSError:  # the process or thread ended meanwhile
            continue
    return held


def pin_loop_thread(cpu: int) -> dict[int, set[int]] | None:
    """Pin the calling thread to ``cpu`` and every other thread of the process to the other
    allowed CPUs; return the previous affinity of each thread (None if not possible)."""
    allowed = os.sched_getaffinity(0)
    if cpu not in allowed:
        warnings.warn(f"CPU {cpu} is not one of {sorted(allowed)}; not pinning", stacklevel=3)
        return None
    others = (allowed - {cpu}) or allowed
    me = _thread_id()
    previous: dict[int, set[int]] = {}
    for tid in _thread_ids():
        try:
            previous[tid] = os.sched_getaffinity(tid)
            os.sched_setaffinity(tid, {cpu} if tid == me else others)
        except OSError:  # the thread ended meanwhile
            continue
    return previous


def _restore_affinity(previous: dict[int, set[int]]) -> None:
    for tid, cpus in previous.items():
        try:
            os.sched_setaffinity(tid, cpus)
        except OSError:
            continue


def _thread_id() -> int:
    import threading

    return threading.get_native_id()


def _thread_ids() -> list[int]:
    try:
        return [int(t) for t in os.listdir("/proc/self/task")]
    except OSError:
        return [_thread_id()]


def _libc() -> ctypes.CDLL:
    return ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)


def _mlockall() -> bool:
    try:
        status: int = _libc().mlockall(_MCL_CURRENT | _MCL_FUTURE)  # a C int
        return status == 0
    except (OSError, AttributeError):  # no libc (not Linux) or no mlockall
        return False


@contextmanager
def cpus_awake(cpu: int | None) -> Iterator[tuple[int, ...]]:
    """Hold ``cpu`` (None: every CPU) out of halt for the context; yield the CPUs held, empty
    if it is not possible here (not Linux, not root). Nested contexts keep the outer one's; a
    core another process holds already stays held (by that process); a CPU without a setting
    of its own falls back to every CPU."""
    global _held_awake
    if _held_awake:  # nested: the outer context holds them
        yield _held_awake
        return
    release: Callable[[], None] | None = None
    held: tuple[int, ...] = ()
    if cpu is not None and _cpu_limit(cpu) == "n/a":
        held = (cpu,)  # another session's loop on this core holds it, and puts it back
    elif cpu is not None:
        release = _hold_one_cpu(cpu)
        held = (cpu,) if release is not None else ()
    if not held and (fd := _hold_every_cpu()) is not None:
        release, held = (lambda: os.close(fd)), tuple(sorted(os.sched_getaffinity(0)))
    _held_awake = held
    try:
        yield held
    finally:
        _held_awake = ()
        if release is not None:
            release()


def _hold_every_cpu() -> int | None:
    """Open a 0 µs machine-wide CPU-latency request; the open file descriptor, or None."""
    try:
        fd = os.open(_CPU_LATENCY_QOS, os.O_WRONLY)
    except OSError:
        return None
    try:
        os.write(fd, struct.pack("i", 0))  # the device takes a native s32 [µs]
    except OSError:
        os.close(fd)
        return None
    return fd


#: Run by the guardian: wait for its stdin to close; unless told "done" first, the process
#: that held the CPU died without putting the setting back, so put it back.
_GUARDIAN = """
import os, sys
try:
    os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
except OSError:
    pass
if sys.stdin.buffer.read() != b"done":
    with open(sys.argv[1], "w") as f:
        f.write(sys.argv[2])
"""


def _cpu_limit(cpu: int) -> str | None:
    """``cpu``'s resume-latency limit as sysfs shows it (``n/a``: 0, poll only; ``0``: none),
    or None where there is no such setting."""
    try:
        with open(_CPU_RESUME_LATENCY.format(cpu=cpu)) as f:
            return f.read().strip()
    except OSError:
        return None


def _hold_one_cpu(cpu: int) -> Callable[[], None] | None:
    """Set ``cpu``'s resume-latency limit to 0 (``n/a``: poll, never halt); return what puts
    the old one back, or None if it cannot be set (no such setting, not root)."""
    path = _CPU_RESUME_LATENCY.format(cpu=cpu)
    old = _cpu_limit(cpu)
    if old is None:
        return None
    try:
        with open(path, "w") as f:
            f.write("n/a")
    except OSError:
        return None
    guardian = subprocess.Popen(
        [sys.executable, "-I", "-S", "-c", _GUARDIAN, path, old],
        stdin=subprocess.PIPE,
        start_new_session=True,  # a Ctrl-C to the session's process group must not stop it
    )

    def restore() -> None:
        with contextlib.suppress(OSError), open(path, "w") as f:
            f.write(old)
        with contextlib.suppress(OSError, subprocess.TimeoutExpired):
            guardian.communicate(b"done", timeout=5)

    return restore


def cpus_held_awake() -> tuple[int, ...]:
    """The CPUs held out of halt for this process now (:func:`cpus_awake`: by it, or its
    core by another session's loop there); empty if none."""
    return _held_awake


def _is_fifo() -> bool:
    try:
        return os.sched_getscheduler(0) == os.SCHED_FIFO
    except (AttributeError, OSError):
        return False


def _raise_priority(priority: int) -> tuple[int, os.sched_param] | None:
    try:
        previous = (os.sched_getscheduler(0), os.sched_getparam(0))
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (AttributeError, OSError) as exc:
        warnings.warn(
            f"real-time priority {priority} not granted ({exc}); running without it",
            RuntimeWarning,
            stacklevel=3,
        )
        return None
    return previous


__all__ = [
    "LOOP_THREAD_NAME",
    "cpus_awake",
    "cpus_held_awake",
    "free_cpu",
    "pin_loop_thread",
    "pinned",
    "realtime_process",
]
