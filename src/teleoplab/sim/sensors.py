"""Sensor models with the real sensors' flaws (§4.2.1, §5.3.1). Pure numpy, no MuJoCo.

* :class:`PressureArrays` — the PR2's two fingertip arrays (Pressure Profile Systems): 22 cells
  per finger (15 on the pad), a new frame every 41 ms (24.4 Hz), little noise but hysteresis
  (a play operator per cell), drift (a slow trend plus a random walk, per cell) and a
  left/right mismatch (the right array reads 15 % low, cells vary by 8 %), plus a constant
  per-cell offset that the renderer's tare (mean of the first 0.25 s) removes.
* :class:`WristAccelerometer` — the Bosch BMA150: 3 kHz samples delivered in 1 kHz packets of
  three, ±78 m/s² saturation, 0.153 m/s² steps (10 bits over ±8 g). It carries the rigid-body
  acceleration from the physics, contact transients as decaying sinusoids
  ``A(v) e^(-Bt) sin(2πft)`` with amplitude growing with impact velocity (Okamura, Cutkosky &
  Dennerlein 2001, IEEE/ASME T-Mech), and the robot's ego-vibrations: gear-mesh tones of the
  gripper motor while the aperture changes, broadband arm-motion noise and a steady fan line.
* :class:`PlatformSensors` — the blue target's one-axis load cell and two two-axis ADXL321s
  (±18 g), sampled at 1 kHz.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.sim.accel_noise import NoiseSecond
from teleoplab.sim.sensor_kernels import warm_up, wrist_packet, wrist_packets

G_M_S2 = 9.80665
#: Ticks :meth:`WristAccelerometer.queue` has room for at first (it grows when needed).
QUEUE_START_PACKETS = 64
#: Packets between two slices of work on the next second of pre-computed noise (offset by
#: half of it from the grasp station's physics guard, which runs every tenth step).
NOISE_WORK_EVERY = 10
PAD_CELLS = slice(7, 22)  # PR2 order: 0 back, 1-6 sides, 7-21 the 3 x 5 pad (sim.mjcf)


class PressureArrays:
    """Both fingertip arrays; :meth:`sample` returns a new ``(2, 22)`` frame (N) when one is due."""

    rate_hz = 24.4

    def __init__(
        self,
        *,
        seed: int = 0,
        right_gain: float = 0.85,
        cell_gain_sd: float = 0.08,
        offset_sd_n: float = 0.04,
        drift_trend_sd_n_per_s: float = 0.0015,
        drift_walk_n_per_sqrt_s: float = 0.002,
        hysteresis_n: float = 0.01,
        hysteresis_share: float = 0.03,
    ) -> None:
        if not 0 < right_gain <= 2:
            raise ConfigError(f"right_gain must be in (0, 2], got {right_gain}")
        rng = np.random.default_rng(seed)
        self._rng = rng
        self.gain = rng.normal(1.0, cell_gain_sd, (2, 22)) * np.array([[1.0], [right_gain]])
        self.offset_n = rng.normal(0.0, offset_sd_n, (2, 22))
        self._trend = rng.normal(0.0, drift_trend_sd_n_per_s, (2, 22))
        self._walk_sd = drift_walk_n_per_sqrt_s
        self._hyst = (hysteresis_n, hysteresis_share)
        self._play = np.zeros((2, 22))
        self._walk = np.zeros((2, 22))
        self.next_frame_s = 0.0  # when the next frame is due (s)
        self._last_t = 0.0
        self.frame = self.offset_n.copy()

    def sample(self, t_s: float, cells_n: np.ndarray) -> np.ndarray | None:
        """Feed the true cell forces (44 or (2, 22), N); a new frame every 41 ms, else ``None``."""
        if t_s + 1e-9 < self.next_frame_s:
            return None
        dt = t_s - self._last_t
        self._last_t, self.next_frame_s = t_s, self.next_frame_s + 1.0 / self.rate_hz
        true = np.asarray(cells_n, dtype=float).reshape(2, 22)
        width = self._hyst[0] + self._hyst[1] * true
        # play-operator hysteresis (np.clip's arithmetic with its two ufuncs: its Python
        # wrapper cost more than the work, in the tick a frame arrives)
        self._play = np.minimum(np.maximum(self._play, true - width), true + width)
        self._walk += self._rng.normal(0.0, self._walk_sd * np.sqrt(max(dt, 0.0)), (2, 22))
        drift = self._trend * t_s + self._walk
        self.frame = self.gain * self._play + self.offset_n + drift
        return self.frame

    @staticmethod
    def pad_sums(frame: np.ndarray) -> np.ndarray:
        """The 15 pad cells of each finger summed (N): one reading per finger (§4.3.2)."""
        return np.asarray(frame).reshape(2, 22)[:, PAD_CELLS].sum(axis=1)


@dataclass(frozen=True)
class TransientModel:
    """Okamura et al. 2001 decaying sinusoid: amplitude per impact speed, frequency, decay."""

    gain_m_s2_per_m_s: float = 150.0
    frequency_hz: float = 320.0
    decay_per_s: float = 90.0


class WristAccelerometer:
    """Bosch BMA150 at the PR2 wrist: :meth:`packet` returns three samples (3, 3) per 1 ms tick."""

    fs_hz = 3000
    range_m_s2 = 78.0
    lsb_m_s2 = 2 * 78.0 / 1024

    def __init__(
        self,
        *,
        seed: int = 0,
        transient: TransientModel | None = None,
        fan_hz: float = 1000.0,
        fan_m_s2: float = 1.5,
        motor_tones_hz: tuple[float, ...] = (265.0, 530.0),
        motor_m_s2_at_full_rate: float = 3.0,
        arm_m_s2_per_m_s: float = 4.0,
        noise_m_s2: float = 0.05,
    ) -> None:
        self._rng = np.random.default_rng(seed)
        self.transient = tm = transient or TransientModel()
        self._fan = (2 * np.pi * fan_hz / self.fs_hz, fan_m_s2)
        self._tones = 2 * np.pi * np.asarray(motor_tones_hz) / self.fs_hz
        self._motor_gain = motor_m_s2_at_full_rate / 0.04
        self._noise = noise_m_s2
        t = np.arange(int(self.fs_hz * np.log(100) / tm.decay_per_s) + 3) / self.fs_hz
        self._kernel = np.exp(-tm.decay_per_s * t) * np.sin(2 * np.pi * tm.frequency_hz * t)
        #: packets a transient lasts (whole packets of the kernel); its packet j uses row j
        self._kernel_packets = (len(self._kernel) - 3) // 3 + 1
        self._kernel_rows = self._kernel[: 3 * self._kernel_packets].reshape(-1, 3)
        self._kernel_gains = np.array(
            [arm_m_s2_per_m_s, self._motor_gain, self.range_m_s2, self.lsb_m_s2, 1 / self.lsb_m_s2]
        )
        self._active: list[tuple[int, float, np.ndarray]] = []  # (first packet, A, direction)
        self._tick = 0  # packets delivered so far
        self._queued_rigid = np.empty((QUEUE_START_PACKETS, 3))
        self._queued_rate = np.empty(QUEUE_START_PACKETS)
        self._queued_speed = np.empty(QUEUE_START_PACKETS)
        self._queued = 0
        self.last_packet = np.zeros((3, 3))
        self._next: NoiseSecond | None = None  # the second after the current one, in the making
        self._refill(0)
        warm_up()  # the compiled packet kernels, loaded now rather than in a loop's first tick

    def _refill(self, first_sample: int) -> None:
        """The second of noise, fan line and motor tones from ``first_sample`` on (1000 packets
        of 3 x 3): what :meth:`packet` has built of it beforehand, the rest now."""
        nxt = self._next
        if nxt is not None and nxt.first_sample == first_sample:
            self._base, self._arm, self._tone = nxt.finish()
        else:  # the first second
            self._base, self._arm, self._tone = NoiseSecond(
                *self._noise_args(first_sample)
            ).finish()
        self._next = NoiseSecond(*self._noise_args(first_sample + 3000))
        self._at = 0

    def _noise_args(
        self, first_sample: int
    ) -> tuple[np.random.Generator, float, tuple[float, float], np.ndarray, int]:
        return self._rng, self._noise, self._fan, self._tones, first_sample

    def impact(self, speed_m_s: float, direction: np.ndarray, coupling: float = 1.0) -> float:
        """A contact transient starting with the next sample (speed in m/s, unit direction);
        returns its amplitude (m/s²; below 1e-3 m/s² nothing is added)."""
        amp = self.transient.gain_m_s2_per_m_s * abs(speed_m_s) * coupling
        if amp > 1e-3:  # it starts with the first packet not yet delivered (or queued)
            start = self._tick + self._queued
            self._active.append((start, amp, np.asarray(direction, dtype=float)))
        return amp

    def packet(
        self, rigid_m_s2: np.ndarray, aperture_rate_m_s: float, hand_speed_m_s: float
    ) -> np.ndarray:
        """Three 3 kHz samples (rows) of (x, y, z) in m/s², saturated and quantised (compiled:
        :func:`~teleoplab.sim.sensor_kernels.wrist_packet`)."""
        if self._queued:
            raise RuntimeError("packet() while ticks are queued: flush() them first")
        if self._at == 1000:
            self._refill(3000 * (self._tick // 1000))
        k, active = self._at, self._active
        starts, amplitudes, directions = _transient_arrays(active) if active else _NO_TRANSIENTS
        out = np.empty((3, 3))
        wrist_packet(
            out,
            self._base,
            self._arm,
            self._tone,
            k,
            float(rigid_m_s2[0]),
            float(rigid_m_s2[1]),
            float(rigid_m_s2[2]),
            float(hand_speed_m_s),
            float(aperture_rate_m_s),
            self._kernel_gains,
            starts,
            amplitudes,
            directions,
            self._kernel_rows,
            self._tick,
        )
        if active:  # those whose last packet this was are over
            self._active = [a for a in active if self._tick - a[0] + 1 < self._kernel_packets]
        if k % NOISE_WORK_EVERY == 5 and self._next is not None:  # a slice of the next second
            self._next.work()
        self._at += 1
        self._tick += 1
        self.last_packet = out
        return out

    # -- the same packets in blocks -------------------------------------------------------
    def queue(
        self, rigid_m_s2: np.ndarray, aperture_rate_m_s: float, hand_speed_m_s: float
    ) -> None:
        """Queue one tick's inputs; :meth:`flush` turns the queue into packets.

        The packets depend only on these inputs, the transients started meanwhile
        (:meth:`impact` between two ``queue`` calls starts with the next queued tick) and the
        sensor's own noise, so computing them later, many at once, gives exactly the packets
        that :meth:`packet` would have given tick by tick.
        """
        i = self._queued
        if i == len(self._queued_rate):  # grow: nothing queued is ever dropped
            self._queued_rigid = np.resize(self._queued_rigid, (2 * i, 3))
            self._queued_rate = np.resize(self._queued_rate, 2 * i)
            self._queued_speed = np.resize(self._queued_speed, 2 * i)
        self._queued_rigid[i] = rigid_m_s2
        self._queued_rate[i] = aperture_rate_m_s
        self._queued_speed[i] = hand_speed_m_s
        self._queued = i + 1

    def flush(self) -> np.ndarray:
        """The queued ticks' packets, ``(n, 3, 3)`` (tick, sample, axis); empties the queue."""
        n, done = self._queued, 0
        out = np.empty((n, 3, 3))
        while done < n:  # in runs that do not cross a refill of the pre-computed noise
            if self._at == 1000:
                self._refill(3000 * (self._tick // 1000))
            run = min(n - done, 1000 - self._at)
            self._packets(out[done : done + run], slice(done, done + run))
            done += run
        self._queued = 0
        if n:
            self.last_packet = out[-1]
        return out

    def _packets(self, out: np.ndarray, queued: slice) -> None:
        """:meth:`packet`'s arithmetic, element for element, over a run of queued ticks."""
        n, k, first = len(out), self._at, self._tick
        active = self._active
        starts, amplitudes, directions = _transient_arrays(active) if active else _NO_TRANSIENTS
        wrist_packets(
            out,
            self._base[k : k + n],
            self._arm[k : k + n],
            self._tone[k : k + n],
            self._queued_rigid[queued],
            self._queued_speed[queued],
            self._queued_rate[queued],
            self._kernel_gains,
            starts,
            amplitudes,
            directions,
            self._kernel_rows,
            first,
        )
        end = first + n - self._kernel_packets  # transients that started before it are over
        self._active = [a for a in active if a[0] > end]
        self._at += n
        self._tick += n


_NO_TRANSIENTS = (np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros((0, 3)))


def _transient_arrays(
    active: list[tuple[int, float, np.ndarray]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(first packet, amplitude, direction) of each active transient, as arrays."""
    return (
        np.array([a[0] for a in active], dtype=np.int64),
        np.array([a[1] for a in active], dtype=np.float64),
        np.array([a[2] for a in active], dtype=np.float64).reshape(-1, 3),
    )


class PlatformSensors:
    """Load cell (N, tared at rest) and the two ADXL321s (A: x, z; B: y, z; m/s², ±18 g)."""

    range_m_s2 = 18 * G_M_S2

    def __init__(
        self, *, seed: int = 0, force_noise_n: float = 0.02, accel_noise_m_s2: float = 0.1
    ) -> None:
        self._rng = np.random.default_rng(seed)
        self._force_noise = force_noise_n
        self._acc_noise = accel_noise_m_s2
        self.tare_n = 0.0

    def tare(self, loadcell_raw_n: float) -> None:
        self.tare_n = float(loadcell_raw_n)

    def read(self, loadcell_raw_n: float, adxl_a: np.ndarray, adxl_b: np.ndarray) -> np.ndarray:
        """One 1 kHz sample: ``[force_n, a_x, a_z, b_y, b_z]``."""
        noise = self._rng.standard_normal(5)
        acc = np.array([adxl_a[0], adxl_a[2], adxl_b[1], adxl_b[2]])
        acc = np.clip(acc + self._acc_noise * noise[1:], -self.range_m_s2, self.range_m_s2)
        force = loadcell_raw_n - self.tare_n + self._force_noise * noise[0]
        return np.concatenate(([force], acc))

    def read_block(
        self, loadcell_raw_n: np.ndarray, adxl_a: np.ndarray, adxl_b: np.ndarray
    ) -> np.ndarray:
        """Many 1 kHz samples at once: ``(n, 5)`` as :meth:`read` (the model is memoryless;
        the same operations in place, so the same numbers, in a few array calls)."""
        n = len(loadcell_raw_n)
        noise = self._rng.standard_normal((n, 5))
        out = np.empty((n, 5))
        acc = out[:, 1:]
        acc[:, :2] = adxl_a[:, ::2]  # A: x, z
        acc[:, 2:] = adxl_b[:, 1:]  # B: y, z
        acc += self._acc_noise * noise[:, 1:]
        np.clip(acc, -self.range_m_s2, self.range_m_s2, out=acc)
        force = out[:, 0]
        np.subtract(loadcell_raw_n, self.tare_n, out=force)
        force += self._force_noise * noise[:, 0]
        return out
