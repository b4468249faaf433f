"""The five presence-questionnaire sliders after each block (§5.3.1, after Witmer & Singer's
Presence questionnaire), answered from what the simulated person experienced in the block.

Each rating (0-100) rises and falls with things the person noticed, never with the condition:
how often contact was felt before it was seen, how much of the holding time a force or
pressure was felt, taps felt at placement, problems seen (knock-overs, failed lifts, slips,
drops), how long trials took and how hard the device fought the hand. Weights are ours.
"""

from __future__ import annotations

import numpy as np

from teleoplab.operator.grasping import Experience

QUESTIONS = (
    "How easy was it to complete the task?",
    "How confident were you in sensing the robot's environment?",
    "How confident were you in your ability to move the object?",
    "How consistent was the task experience with your real-world experience?",
    "How would you rate your overall experience?",
)
SHORT_NAMES = ("ease", "sensing", "moving", "consistency", "overall")


def rate_block(
    experiences: list[Experience],
    trial_times_s: list[float],
    *,
    bias: float,
    noise_sd: float,
    rng: np.random.Generator,
) -> dict[str, float]:
    """The five ratings for one block of trials."""
    n = max(len(experiences), 1)
    grasps = max(sum(e.grasps for e in experiences), 1)
    felt_first = sum(e.contact_felt_first for e in experiences) / grasps
    hold = sum(e.hold_time_s for e in experiences)
    felt_hold = sum(e.hold_felt_s for e in experiences) / hold if hold > 0 else 0.0
    taps = min(sum(e.taps_felt for e in experiences) / n, 1.0)
    problems = sum(e.problems_seen for e in experiences) / n
    efforts = [float(np.mean(e.effort)) for e in experiences if e.effort]
    effort_mm = 1000 * float(np.mean(efforts)) if efforts else 0.0
    slow = max(float(np.mean(trial_times_s or [10.0])) - 8.0, 0.0)
    ease = 78 - 9 * problems - 2.0 * slow - 0.4 * effort_mm
    sensing = 45 + 25 * felt_first + 12 * taps + 8 * felt_hold - 5 * problems
    moving = 74 - 12 * problems + 6 * felt_hold
    consistency = 48 + 18 * felt_hold + 10 * felt_first + 5 * taps - 4 * problems
    base = np.array([ease, sensing, moving, consistency])
    overall = float(base.mean()) + 2.0
    values = np.append(base, overall) + bias + rng.normal(0.0, noise_sd, 5)
    return dict(zip(SHORT_NAMES, np.clip(values, 0.0, 100.0).round(1).tolist(), strict=True))
