"""What a simulated person brings to pick-and-place: sensing latencies and thresholds, closing
speed, grip habits and visual uncertainty, drawn per person from published ranges.

Sources (see also /work/shared/reference/literature.md):

* touch-triggered voluntary grip change ≈ 150 ms (Johansson & Westling 1987, Exp Brain Res
  66:141); tactile information reaches fingertip forces ≈ 100 ms after contact (Jenmalm &
  Johansson 1997, J Neurosci 17:4486); automatic grip response to slip 74 ± 9 ms
  (Johansson & Westling 1987).
* visual reaction ≈ 180-200 ms, plus the robot camera's 15 frames/s (§5.2.1) and display;
  visual corrections after 110-200 ms (Saunders & Knill 2005).
* grip safety margin 10-40 % above the slip force (Westling & Johansson 1984); without force
  feedback people grip harder (Gibo, Bastian & Okamura 2014) — here that is not a rule but the
  consequence of closing past the seen contact by a habitual margin when nothing is felt.
* vibrotactile detection: U-shaped threshold with its minimum near 250 Hz (Verrillo; Brisben
  et al. 1999); expressed here as an RMS vibratory force on the fingertip (derived, see
  ``vibration_threshold_n``).
* motor noise proportional to movement size (Harris & Wolpert 1998).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GraspTraits:
    """One person's pick-and-place parameters (SI units)."""

    visual_latency_s: float = 0.22
    touch_latency_s: float = 0.15
    kinesthetic_latency_s: float = 0.15
    vibration_latency_s: float = 0.17
    close_speed_m_s: float = 0.08  # natural pinch closing; the PR2 manages 0.04 (§4.3.1)
    squeeze_margin_m: float = 0.012  # closes this far past the seen contact when nothing is felt
    felt_force_target_n: float = 1.4  # grip force wanted at the fingers through the motor
    pressure_target_n: float = 1.2  # fingertip pressure wanted through the coils
    force_threshold_n: float = 0.25  # kinesthetic detection of a resisting force
    pressure_threshold_n: float = 0.15  # FA-I detection of the platform touching
    vibration_threshold_n: float = 0.03  # RMS vibratory force, near the 250 Hz minimum
    gap_visible_m: float = 0.003  # a gap between finger and object seen on the camera image
    deformation_visible_m: float = 0.003  # a dent seen in the cup wall
    depth_sd_m: float = 0.008  # seeing along the approach (monocular camera)
    lateral_sd_m: float = 0.004
    height_sd_m: float = 0.006
    motor_noise_cv: float = 0.04
    grasp_height_m: float = 0.028  # pads' centre above the object's base
    lift_height_m: float = 0.10
    place_push_m: float = 0.004  # aims this far below the seen contact height
    patience_s: float = 0.35  # how long vision must agree before acting on it
    withdraw_clearance_m: float = 0.01
    movement_time_s_per_m: float = 2.2
    finger_stiffness_n_per_m: float = 300.0
    finger_damping_ns_per_m: float = 4.0
    rating_bias: float = 0.0
    rating_noise: float = 6.0
    ablated: tuple[str, ...] = ()  # rules switched off (operator.mechanisms)


def draw_grasp_traits(rng: np.random.Generator) -> GraspTraits:
    """One person from the population (normal spreads around the values above)."""

    def clipped(mean: float, sd: float, lo: float, hi: float) -> float:
        return float(np.clip(rng.normal(mean, sd), lo, hi))

    return GraspTraits(
        visual_latency_s=clipped(0.22, 0.03, 0.16, 0.32),
        touch_latency_s=clipped(0.15, 0.02, 0.10, 0.22),
        kinesthetic_latency_s=clipped(0.15, 0.025, 0.10, 0.24),
        vibration_latency_s=clipped(0.17, 0.03, 0.11, 0.26),
        close_speed_m_s=float(np.clip(rng.lognormal(np.log(0.075), 0.3), 0.035, 0.2)),
        squeeze_margin_m=clipped(0.012, 0.005, 0.002, 0.03),
        felt_force_target_n=clipped(1.4, 0.4, 0.6, 2.6),
        pressure_target_n=clipped(1.2, 0.35, 0.5, 2.4),
        force_threshold_n=clipped(0.25, 0.06, 0.12, 0.45),
        pressure_threshold_n=clipped(0.15, 0.04, 0.06, 0.3),
        vibration_threshold_n=float(np.clip(rng.lognormal(np.log(0.03), 0.35), 0.01, 0.1)),
        gap_visible_m=clipped(0.003, 0.001, 0.0015, 0.006),
        deformation_visible_m=clipped(0.003, 0.001, 0.0015, 0.006),
        depth_sd_m=clipped(0.008, 0.002, 0.004, 0.014),
        lateral_sd_m=clipped(0.004, 0.001, 0.002, 0.007),
        height_sd_m=clipped(0.006, 0.0015, 0.003, 0.011),
        motor_noise_cv=clipped(0.04, 0.01, 0.02, 0.07),
        grasp_height_m=clipped(0.028, 0.005, 0.018, 0.045),
        lift_height_m=clipped(0.10, 0.015, 0.06, 0.14),
        place_push_m=clipped(0.004, 0.002, 0.0, 0.01),
        patience_s=clipped(0.35, 0.12, 0.1, 0.8),
        withdraw_clearance_m=clipped(0.01, 0.004, 0.002, 0.02),
        movement_time_s_per_m=clipped(2.2, 0.4, 1.4, 3.2),
        finger_stiffness_n_per_m=clipped(300.0, 70.0, 150.0, 500.0),
        finger_damping_ns_per_m=clipped(4.0, 1.0, 2.0, 7.0),
        rating_bias=float(rng.normal(0.0, 8.0)),
        rating_noise=clipped(6.0, 2.0, 2.0, 10.0),
    )
