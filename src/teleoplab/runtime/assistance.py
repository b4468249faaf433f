"""Blended assistance in a session: log each requested change of the level and when the
rate limit lets it arrive (:mod:`teleoplab.mapping.blend`).

The schedule is in the log's ``mapping`` metadata (a replay rebuilds it); these events make
the changes visible on the session's timeline: ``assistance`` with ``requested`` at the
change's tick, and ``assistance_reached`` at the first tick the level equals it.
"""

from __future__ import annotations

from collections.abc import Callable

from teleoplab.mapping.blend import BlendedMapping


def assistance_events(blend: BlendedMapping) -> Callable[[object, float], None]:
    """An ``on_tick(runtime, t_s)`` that appends the level's events to the runtime's log."""
    changes = list(blend.schedule.changes)
    pending_reach: list[float] = []

    def on_tick(runtime: object, t_s: float) -> None:
        events: list[tuple[float, str, dict[str, object]]] = runtime.safety.events  # type: ignore[attr-defined]
        while changes and changes[0][0] <= t_s:
            _t, target = changes.pop(0)
            events.append((t_s, "assistance", {"requested": target,
                                               "alpha": blend.schedule.alpha_at(t_s)}))  # fmt: skip
            pending_reach[:] = [target]
        if pending_reach and blend.schedule.alpha_at(t_s) == pending_reach[0]:
            events.append((t_s, "assistance_reached", {"alpha": pending_reach.pop()}))

    return on_tick


__all__ = ["assistance_events"]
