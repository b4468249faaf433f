"""The vibrotactile pipeline: accelerometer packets → contact vibration for the coils (4.3.2).

Per 1 kHz packet of three 3 kHz samples of (x, y, z): bad samples are repaired (NaN held at the
last good value; readings at or beyond the BMA150's ±78 m/s² rail clipped and flagged, and the
noise estimate frozen for ``freeze_after_saturation_s`` because a saturated packet is almost
surely an impact); the axes are reduced (sum, or DFT321); the Butterworth band-pass removes
gravity and the 1 kHz line; spectral subtraction removes the robot's ego-vibration (sub-band, the
low-latency default; frame-based; or none). The band-passed signal has zero mean, so it can be
added to the contact/pressure command as 5.2.2 prescribes.

``ego_level_m_s2`` is the mode chapter 5 motivates (6.2: ego-vibration feedback "unexpectedly
proved more beneficial"): instead of removing the ego-vibration, keep it at a set RMS level by
adding back the removed part scaled to that level (at most ``ego_max_gain`` times itself).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from teleoplab.errors import ConfigError
from teleoplab.haptics.bandpass import ACCEL_RATE_HZ, StreamingBandpass
from teleoplab.haptics.frame_subtraction import FrameSpectralSubtractor
from teleoplab.haptics.reduce import AxisReducer
from teleoplab.haptics.subband import SubbandSpectralSubtractor
from teleoplab.haptics.subtraction import EgoSubtractor
from teleoplab.haptics.vibrotactile_packet import vibration_packet, warm_up

FloatArray = NDArray[np.float64]
BMA150_RANGE_M_S2 = 78.0
SUBTRACTIONS = ("subband", "frame", "none")


@dataclass(slots=True)
class VibrationBlock:
    """One processed block: the contact vibration, the removed ego-vibration, and flags."""

    signal_m_s2: FloatArray
    ego_m_s2: FloatArray
    event: bool
    bad_samples: int
    saturated_samples: int


@dataclass(frozen=True)
class VibrationGains:
    """Coil newtons per m/s² for platform out/in contact × gripper still/moving (4.3.2, 5.2.2).

    Out of contact the magnet rests on the foam and vibrations feel stronger (4.3.2), and the
    gripper's own motion leaves a sustained vibration, so those gains are lower. The
    dissertation tuned them so ego-vibrations are barely perceptible; these defaults are ours.
    """

    out_still: float = 0.25
    out_moving: float = 0.12
    in_still: float = 0.5
    in_moving: float = 0.25

    def gain(self, in_contact: bool, moving: bool) -> float:
        if in_contact:
            return self.in_moving if moving else self.in_still
        return self.out_moving if moving else self.out_still


class VibrotactilePipeline:
    """Streaming accelerometer → vibration pipeline; feed blocks of shape ``(n, 3)``."""

    def __init__(
        self,
        *,
        reduce: str = "sum",
        reduce_frame: int = 32,
        bandpass_order: int = 8,
        low_hz: float = 150.0,
        high_hz: float = 750.0,
        subtraction: str = "subband",
        frame: int = 64,
        ego_level_m_s2: float | None = None,
        ego_max_gain: float = 4.0,
        saturation_m_s2: float = BMA150_RANGE_M_S2,
        freeze_after_saturation_s: float = 0.05,
        fs_hz: float = ACCEL_RATE_HZ,
        **subtractor_options: float,
    ) -> None:
        if subtraction not in SUBTRACTIONS:
            raise ConfigError(f"unknown subtraction {subtraction!r}; choose one of {SUBTRACTIONS}")
        if ego_level_m_s2 is not None and ego_level_m_s2 < 0:
            raise ConfigError("ego_level_m_s2 must be >= 0")
        self.fs_hz, self.subtraction = fs_hz, subtraction
        self.reducer = AxisReducer(reduce, frame=reduce_frame)
        self.bandpass = StreamingBandpass(bandpass_order, low_hz, high_hz, fs_hz)
        self.subtractor = _make_subtractor(
            subtraction, frame, low_hz, high_hz, fs_hz, subtractor_options
        )
        self.ego_level_m_s2, self.ego_max_gain = ego_level_m_s2, ego_max_gain
        self.saturation_m_s2 = saturation_m_s2
        self._freeze_samples = int(freeze_after_saturation_s * fs_hz)
        # the usual configuration runs 3-sample packets through one compiled kernel
        self._packet_blocks: tuple[FloatArray, ...] | None = None
        if reduce == "sum" and subtraction == "subband" and ego_level_m_s2 is None:
            assert isinstance(self.subtractor, SubbandSpectralSubtractor)
            self._packet_blocks = (
                self.bandpass.lifted.block_matrix(3),
                self.subtractor.bank.block_matrix(3),
                *self.subtractor._kernel_constants(3),
            )
            warm_up()  # the compiled packet, loaded now rather than in a loop's first tick
        self.reset()

    @property
    def latency_samples(self) -> int:
        """Structural delay (reduction plus subtraction frames), excluding the band-pass's."""
        sub = 0 if self.subtractor is None else self.subtractor.latency_samples
        return self.reducer.latency_samples + sub

    def reset(self) -> None:
        self.reducer.reset()
        self.bandpass.reset()
        if self.subtractor is not None:
            self.subtractor.reset()
        self._last_good = np.zeros(3)
        self._frozen_for = 0
        self._delay = np.zeros(0 if self.subtractor is None else self.subtractor.latency_samples)
        self.bad_samples_total = 0
        self.saturated_samples_total = 0

    def process(
        self, accel_m_s2: FloatArray, *, moving: bool = False, adapt: bool = True
    ) -> VibrationBlock:
        """Process the next ``(n, 3)`` block of accelerations (3 kHz, m/s²).

        A 1 kHz packet of three finite samples inside the rail, in the usual configuration
        (sum, sub-band subtraction, no ego level), runs through the compiled
        :func:`~teleoplab.haptics.vibrotactile_packet.vibration_packet`: the same numbers as
        the general path (:meth:`_process_general`) to the bit, at a tenth of its cost."""
        a = np.ascontiguousarray(accel_m_s2, dtype=np.float64)
        if self._packet_blocks is not None and a.shape == (3, 3):
            block = self._process_packet(a, moving, adapt)
            if block is not None:
                return block
        return self._process_general(a, moving, adapt)

    def _process_packet(self, a: FloatArray, moving: bool, adapt: bool) -> VibrationBlock | None:
        """One packet through the compiled kernel; ``None`` (nothing changed) when a sample
        needs repair, which the general path does."""
        sub = self.subtractor
        assert isinstance(sub, SubbandSpectralSubtractor) and self._packet_blocks is not None
        bp_block, bank_block, rates, settings = self._packet_blocks
        gains, signal, ego = np.empty(sub.n_bands), np.empty(3), np.empty(3)
        event = vibration_packet(
            a,
            self.saturation_m_s2,
            bp_block,
            self.bandpass.lifted.state,
            bank_block,
            sub.bank.state,
            sub._power,
            sub._noise,
            sub._learned,
            rates,
            settings,
            bool(moving),  # (a bool, as the kernel was compiled for: no new signature)
            bool(adapt) and self._frozen_for == 0,
            self._last_good,
            gains,
            signal,
            ego,
        )
        if event < 0:
            return None
        self._frozen_for = max(self._frozen_for - 3, 0)
        sub.gains_, sub.event_ = gains, event == 1
        return VibrationBlock(signal, ego, event == 1, 0, 0)

    def _process_general(self, accel_m_s2: FloatArray, moving: bool, adapt: bool) -> VibrationBlock:
        """:meth:`process` for any block and configuration, stage by stage: repair, reduce,
        band-pass, subtract."""
        xyz, bad, saturated = self._sanitize(accel_m_s2)
        x = self.bandpass.process(self.reducer.process(xyz.T))
        adapt = adapt and self._frozen_for == 0
        self._frozen_for = max(self._frozen_for - len(x), 0)
        if self.subtractor is None:
            return VibrationBlock(x, np.zeros_like(x), False, bad, saturated)
        y = self.subtractor.process(x, moving=moving, adapt=adapt)
        ego = self._delayed(x) - y
        if self.ego_level_m_s2 is not None:
            y = y + self._ego_gain(moving) * ego
        return VibrationBlock(y, ego, bool(self.subtractor.event_), bad, saturated)

    def process_packets(self, packets: FloatArray, moving: NDArray[np.bool_]) -> VibrationBlock:
        """:meth:`process` over consecutive packets, shape ``(m, 3, 3)`` (packet, sample,
        axis), at once: the signal is ``(m, 3)``; ``event``, ``bad_samples`` and
        ``saturated_samples`` are the last packet's; ``ego_m_s2`` is not kept (empty).

        The usual case (every sample finite and inside the rail, the sum reduction, sub-band
        subtraction) runs the linear stages over all packets and only the sub-band gains packet
        by packet; anything else goes packet by packet through :meth:`process`. Both give the
        numbers :meth:`process` gives, the first up to the rounding of a longer lifted filter
        block (~1e-13 relative; tests/haptics/test_blocks.py).
        """
        a = np.asarray(packets, dtype=np.float64)
        m = a.shape[0]
        block_ready = (
            m
            and a.shape[1:] == (3, 3)
            and self.reducer.method == "sum"
            and isinstance(self.subtractor, SubbandSpectralSubtractor)
            and self.ego_level_m_s2 is None
            and np.abs(a).max() < self.saturation_m_s2  # False with a NaN
        )
        if not block_ready:
            blocks = [self.process(p, moving=mv) for p, mv in zip(a, moving, strict=True)]
            signal = np.array([b.signal_m_s2 for b in blocks]).reshape(m, -1)
            last = blocks[-1] if blocks else VibrationBlock(signal, signal, False, 0, 0)
            return VibrationBlock(
                signal, np.zeros(0), last.event, last.bad_samples, last.saturated_samples
            )
        assert isinstance(self.subtractor, SubbandSpectralSubtractor)
        self._last_good = a[-1, -1].copy()
        reduced = a[:, :, 0] + a[:, :, 1] + a[:, :, 2]  # the axes' sum, as AxisReducer adds
        x = self.bandpass.process(reduced.reshape(-1)).reshape(m, 3)  # one lifted product
        # the noise estimate stays frozen after a saturated packet: packet k adapts once the
        # freeze has run out before it (3 samples a packet)
        frozen = self._frozen_for
        adapt = 3 * np.arange(m) >= frozen
        self._frozen_for = max(frozen - 3 * m, 0)
        y = self.subtractor.process_packets(x, moving, adapt)
        return VibrationBlock(y, np.zeros(0), bool(self.subtractor.event_), 0, 0)

    def _sanitize(self, accel: FloatArray) -> tuple[FloatArray, int, int]:
        a = np.asarray(accel, dtype=np.float64).reshape(-1, 3)
        rail = self.saturation_m_s2
        # the usual case (NaN fails the comparison); nine Python floats beat two reductions
        if a.size and all(-rail < v < rail for v in a.ravel().tolist()):
            self._last_good = a[-1].copy()
            return a, 0, 0
        a = a.copy()  # repaired below; never write into the caller's packet
        nan = ~np.isfinite(a)
        bad = int(nan.any(axis=1).sum())
        if bad:
            for i in range(a.shape[0]):  # hold the last good value per axis (rare path)
                a[i, nan[i]] = self._last_good[nan[i]]
                self._last_good = a[i].copy()
        self._last_good = a[-1].copy() if a.shape[0] else self._last_good
        sat = int((np.abs(a) >= rail).any(axis=1).sum())
        if sat:
            np.clip(a, -rail, rail, out=a)
            self._frozen_for = self._freeze_samples
        self.bad_samples_total += bad
        self.saturated_samples_total += sat
        return a, bad, sat

    def _delayed(self, x: FloatArray) -> FloatArray:
        if self._delay.size == 0:
            return x
        joined = np.concatenate([self._delay, x])
        self._delay = joined[len(x) :]
        return joined[: len(x)]

    def _ego_gain(self, moving: bool) -> float:
        assert self.subtractor is not None and self.ego_level_m_s2 is not None
        rms = self.subtractor.noise_rms(moving)
        if rms <= 0.0:
            return 0.0
        return min(self.ego_level_m_s2 / rms, self.ego_max_gain)


def _make_subtractor(
    kind: str, frame: int, low_hz: float, high_hz: float, fs_hz: float, options: dict[str, float]
) -> EgoSubtractor | None:
    if kind == "subband":
        return SubbandSpectralSubtractor(low_hz=low_hz, high_hz=high_hz, fs_hz=fs_hz, **options)  # type: ignore[arg-type]
    if kind == "frame":
        return FrameSpectralSubtractor(frame, fs_hz=fs_hz, **options)
    return None


__all__ = [
    "BMA150_RANGE_M_S2",
    "SUBTRACTIONS",
    "VibrationBlock",
    "VibrationGains",
    "VibrotactilePipeline",
]
