"""Process settings for a wall-clock loop: no garbage-collector pauses, locked memory, CPUs
that never halt, optional real-time priority and a core of its own.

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

Idle CPUs poll instead of halting, by holding a PM QoS CPU-latency request of 0 µs on
``/dev/cpu_dma_latency`` (the kernel's ``Documentation/power/pm_qos_interface.rst``; cyclictest
does the same). On bare metal a halted core wakes from a deep C-state tens of µs late; in a
virtual machine a halted vCPU exits to the host, which may run something else there and
deliver the loop's timer milliseconds late. On this 2-vCPU KVM guest (cpuidle ``haltpoll``,
guest halt polling off) the request cut the runtime's late ticks from 59–106 to 13–25 per
minute (``bench/runtime.py``). The request lasts as long as the file stays open, so a killed
process releases it.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc
import os
import struct
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

_MCL_CURRENT, _MCL_FUTURE = 1, 2  # <sys/mman.h>
_CPU_LATENCY_QOS = "/dev/cpu_dma_latency"
_awake_fd: int | None = None  # this process's open CPU-latency request, if it holds one
#: The kernel name of a pinned loop thread (``ps -L``, ``top -H``): how sessions find the
#: cores other sessions' loops hold.
LOOP_THREAD_NAME = "teleoplab-loop"


@contextmanager
def realtime_process(
    priority: int | None = None,
    *,
    cpu: int | None = None,
    lock_memory: bool = True,
    poll_idle: bool = True,
) -> Iterator[bool]:
    """Yield whether real-time priority was obtained (or was already in force).
    ``poll_idle``: hold the CPUs out of halt for the context (see the module's docstring)."""
    gc.collect()
    gc.freeze()
    was_enabled = gc.isenabled()
    gc.disable()
    already = _is_fifo()
    previous = _raise_priority(priority) if priority and not already else None
    locked = lock_memory and _mlockall()
    awake = _hold_cpus_awake() if poll_idle else None
    try:
        with pinned(cpu):
            yield already or previous is not None
    finally:
        if awake is not None:
            _release_cpus(awake)
        if locked:
            _libc().munlockall()
        if previous is not None:
            os.sched_setscheduler(0, *previous)
        if was_enabled:
            gc.enable()
        gc.unfreeze()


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
        return _libc().mlockall(_MCL_CURRENT | _MCL_FUTURE) == 0
    except (OSError, AttributeError):  # no libc (not Linux) or no mlockall
        return False


def _hold_cpus_awake() -> int | None:
    """Open a 0 µs CPU-latency request; the open file descriptor, or None if the machine
    has no such device or it is not ours to write (not Linux, not root), or one is held."""
    global _awake_fd
    if _awake_fd is not None:  # nested: the outer context holds it
        return None
    try:
        fd = os.open(_CPU_LATENCY_QOS, os.O_WRONLY)
    except OSError:
        return None
    try:
        os.write(fd, struct.pack("i", 0))  # the device takes a native s32 [µs]
    except OSError:
        os.close(fd)
        return None
    _awake_fd = fd
    return fd


def _release_cpus(fd: int) -> None:
    global _awake_fd
    _awake_fd = None
    os.close(fd)


def cpus_held_awake() -> bool:
    """Whether this process holds the CPUs out of halt now (:func:`realtime_process`)."""
    return _awake_fd is not None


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
    "cpus_held_awake",
    "free_cpu",
    "pin_loop_thread",
    "pinned",
    "realtime_process",
]
