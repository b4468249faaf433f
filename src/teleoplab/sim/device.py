"""The wearable device as a 1-DOF plant between the finger and thumb (§4.2.2, Fig. 4.3).

One revolute joint at the index MCP (in the scene's model, so ``mj_step`` integrates it with the
robot), aperture = r·θ with r = 0.056 m, a geared DC motor (275:1, 0.363 N·m continuous at the
output, 4400 encoder counts per output revolution) and the operator's finger as an impedance:
a position actuator whose set point is the person's *intended* angle, with the pinch stiffness
and damping of the person's fingers. The two voice coils act between the device and the
fingertips (equal and opposite forces, no effect on the joint, §4.3.2); what they deliver is
kept here as the stimulus the operator's skin receives: a platform pressed on the fingertip
(positive current) or held away (negative current), and its vibration in both cases.
"""

from __future__ import annotations

import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.sim.scene import PickPlaceScene

RADIUS_M = 0.056
COUNTS_PER_REV = 4400
COIL_PEAK_N = 6.7
MOTOR_CONTINUOUS_NM = 0.363


class DevicePlant:
    """The device joint in ``scene``; the person's fingers set its intended aperture."""

    def __init__(
        self,
        scene: PickPlaceScene,
        *,
        finger_stiffness_n_per_m: float = 300.0,
        finger_damping_ns_per_m: float = 4.0,
    ) -> None:
        self.scene = scene
        self.set_finger_impedance(finger_stiffness_n_per_m, finger_damping_ns_per_m)
        self.coil_n = np.zeros(2)  # force each coil delivers (index, thumb); > 0 presses

    def set_finger_impedance(self, stiffness_n_per_m: float, damping_ns_per_m: float) -> None:
        """Pinch stiffness/damping at the fingertips, as a rotary impedance at the MCP."""
        if stiffness_n_per_m <= 0 or damping_ns_per_m < 0:
            raise ConfigError("finger stiffness must be > 0 and damping >= 0")
        k = stiffness_n_per_m * RADIUS_M**2
        b = damping_ns_per_m * RADIUS_M**2
        m, a = self.scene.model, self.scene.act_finger
        m.actuator_gainprm[a, 0] = k
        m.actuator_biasprm[a, 1:3] = (-k, -b)

    # -- the person's side ---------------------------------------------------------------
    def intend_aperture(self, aperture_m: float) -> None:
        self.scene.data.ctrl[self.scene.act_finger] = max(aperture_m, 0.0) / RADIUS_M

    def aperture_m(self) -> float:
        return RADIUS_M * float(self.scene.data.qpos[self.scene.qadr_device])

    def aperture_rate_m_s(self) -> float:
        return RADIUS_M * float(self.scene.data.qvel[self.scene.vadr_device])

    def felt_motor_force_n(self) -> float:
        """Force the motor applies at the fingertips (N, > 0 opens the hand)."""
        return float(self.scene.data.actuator_force[self.scene.act_motor]) / RADIUS_M

    def fingertip_pressure_n(self) -> np.ndarray:
        """Platform force on each fingertip pad (N): only while the coil pushes (§4.2.2)."""
        return np.maximum(self.coil_n, 0.0)

    # -- the renderer's side -------------------------------------------------------------
    def encoder_counts(self) -> int:
        theta = float(self.scene.data.qpos[self.scene.qadr_device])
        return round(theta / (2 * np.pi) * COUNTS_PER_REV)

    def command(self, motor_torque_nm: float, coil_forces_n: np.ndarray) -> None:
        """Apply the renderer's command (clipped to what the hardware can do)."""
        self.scene.data.ctrl[self.scene.act_motor] = float(
            np.clip(motor_torque_nm, -MOTOR_CONTINUOUS_NM, MOTOR_CONTINUOUS_NM)
        )
        np.clip(coil_forces_n, -COIL_PEAK_N, COIL_PEAK_N, out=self.coil_n)

    def command_motor(self, motor_torque_nm: float) -> None:
        """The motor half of :meth:`command` (scalar, for the 1 kHz loop)."""
        tau = min(max(motor_torque_nm, -MOTOR_CONTINUOUS_NM), MOTOR_CONTINUOUS_NM)
        self.scene.data.ctrl[self.scene.act_motor] = tau

    def command_coils(self, coil_index_n: float, coil_thumb_n: float) -> None:
        """The coils' half of :meth:`command` (they act on the fingertips, not the joint)."""
        self.coil_n[0] = min(max(coil_index_n, -COIL_PEAK_N), COIL_PEAK_N)
        self.coil_n[1] = min(max(coil_thumb_n, -COIL_PEAK_N), COIL_PEAK_N)

    def command_fast(
        self, motor_torque_nm: float, coil_index_n: float, coil_thumb_n: float
    ) -> None:
        """:meth:`command` with scalars, for the 1 kHz loop."""
        tau = min(max(motor_torque_nm, -MOTOR_CONTINUOUS_NM), MOTOR_CONTINUOUS_NM)
        self.scene.data.ctrl[self.scene.act_motor] = tau
        self.coil_n[0] = min(max(coil_index_n, -COIL_PEAK_N), COIL_PEAK_N)
        self.coil_n[1] = min(max(coil_thumb_n, -COIL_PEAK_N), COIL_PEAK_N)
