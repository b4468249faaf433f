"""The wrist accelerometer's compiled packets: each packet is the sensor model written in
numpy (to the bit), the block form (``queue`` + ``flush``) gives the per-tick packets, and its
second of pre-computed noise built a slice at a time is the one-go recipe."""

from __future__ import annotations

import numpy as np

from teleoplab.sim.accel_noise import NoiseSecond
from teleoplab.sim.sensors import WristAccelerometer


def test_packet_is_the_sensor_model_in_numpy() -> None:
    wrist = WristAccelerometer(seed=3, arm_m_s2_per_m_s=4.0, motor_m_s2_at_full_rate=3.0)
    tm, lsb = wrist.transient, wrist.lsb_m_s2
    t = np.arange(int(3000 * np.log(100) / tm.decay_per_s) + 3) / 3000
    ring = np.exp(-tm.decay_per_s * t) * np.sin(2 * np.pi * tm.frequency_hz * t)
    rows = ring[: 3 * ((len(ring) - 3) // 3 + 1)].reshape(-1, 3)  # whole packets of it
    rng, impacts = np.random.default_rng(0), []
    for k in range(2600):  # across two refills of the pre-computed noise
        if k % 37 == 0:  # overlapping transients
            direction = rng.normal(size=3)
            direction /= np.linalg.norm(direction)
            impacts.append((k, wrist.impact(0.2, direction), direction))
        rigid = rng.normal(0.0, 30.0, 3)  # the rail is reached now and then
        rate, speed = rng.choice([0.0, 1e-4, 0.03]), rng.choice([0.0, 5e-4, 0.5])
        got = wrist.packet(rigid, rate, speed)
        i = wrist._at - 1  # this packet's row of the pre-computed second (tested below)
        want = wrist._base[i] + rigid
        if speed > 1e-3:  # arm-motion noise while the hand moves
            want += (4.0 * speed) * wrist._arm[i]
        motor = 3.0 / 0.04 * abs(rate)
        if motor > 0.01:  # gear-mesh tones while the aperture changes
            want += motor * wrist._tone[i]
        for start, amplitude, direction in impacts:
            if 0 <= k - start < len(rows):
                want += (amplitude * rows[k - start])[:, None] * direction
        want = np.maximum(np.minimum(want, 78.0), -78.0)  # saturation, then 10-bit steps
        assert np.array_equal(got, np.rint(want * (1.0 / lsb)) * lsb)
    ringing = [start for start, _, _ in impacts if 2600 - start < len(rows)]
    assert [a[0] for a in wrist._active] == ringing  # the others are over and forgotten


def test_queue_and_flush_equal_packet() -> None:
    rng = np.random.default_rng(5)
    n = 2600  # crosses the pre-computed noise's refills at 1000 and 2000 packets
    rigid = rng.normal(0, 30, (n, 3))
    rate = rng.choice([0.0, 1e-4, 0.03, -0.02], n)
    speed = rng.choice([0.0, 5e-4, 0.2], n)
    impacts = {
        int(k): (rng.uniform(0, 0.3), np.eye(3)[rng.integers(3)]) for k in rng.integers(0, n, 60)
    }
    a, b = WristAccelerometer(seed=2), WristAccelerometer(seed=2)
    one = []
    for k in range(n):
        if k in impacts:
            a.impact(*impacts[k], 0.7)
        one.append(a.packet(rigid[k], rate[k], speed[k]))
    many, k = [], 0
    while k < n:
        m = int(rng.integers(1, 40))
        for j in range(k, min(k + m, n)):
            if j in impacts:
                b.impact(*impacts[j], 0.7)
            b.queue(rigid[j], rate[j], speed[j])
        many.append(b.flush())
        k += m
    assert np.array_equal(np.array(one), np.concatenate(many))


def test_noise_second_built_in_slices_equals_the_one_go_recipe() -> None:
    fan, tones = (2 * np.pi / 3, 1.5), 2 * np.pi * np.array([265.0, 530.0]) / 3000
    sliced = NoiseSecond(np.random.default_rng(4), 0.05, fan, tones, 3000)
    for _ in range(47):  # half the jobs in slices, then the rest at once
        assert sliced.work()
    base, arm, tone = sliced.finish()
    rng, idx = np.random.default_rng(4), 3000 + np.arange(3000)  # the recipe in one go
    want_base = 0.05 * rng.standard_normal((1000, 3, 3))
    want_base[:, :, 0] += (fan[1] * np.sin(fan[0] * idx)).reshape(1000, 3)
    want_arm = rng.standard_normal((1000, 3, 3))
    want_tone = np.sin(tones[:, None] * idx).sum(axis=0).reshape(1000, 3, 1) * [0.0, 1.0, 0.5]
    assert np.array_equal(base, want_base)
    assert np.array_equal(arm, want_arm)
    assert np.array_equal(tone, want_tone)
