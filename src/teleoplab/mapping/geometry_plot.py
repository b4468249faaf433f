"""The warped-workspace figure of Fig. 3.1/3.4: a human workspace and where a mapping sends it.

The human workspace (tan) is the semicircle of radius arm length with a Cartesian grid; the
same grid mapped to the robot (blue) shows how the mapping stretches, turns and shears space;
the robot's workspace (brown outline) shows what it can reach. Figures are drawn on matplotlib's
Agg canvas directly (no pyplot state, no display needed).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from teleoplab.mapping.geometry import RobotWorkspace
from teleoplab.mapping.protocol import Mapping, MappingModel
from teleoplab.mapping.workspace import semicircle_boundary
from teleoplab.validation import FloatArray

HUMAN_COLOUR, MAPPED_COLOUR, ROBOT_COLOUR = "#c8a165", "#2b6cb0", "#7b4a2a"


def grid_lines(radius_m: float, spacing_m: float = 0.1, n: int = 200) -> list[FloatArray]:
    """Lines of a Cartesian grid clipped to the semicircle, each as (n, 2) points."""
    lines = []
    for x in np.arange(-radius_m, radius_m + 1e-9, spacing_m):
        top = np.sqrt(max(radius_m**2 - x**2, 0.0))
        lines.append(np.column_stack([np.full(n, x), np.linspace(0, top, n)]))
    for y in np.arange(0.0, radius_m + 1e-9, spacing_m):
        half = np.sqrt(max(radius_m**2 - y**2, 0.0))
        lines.append(np.column_stack([np.linspace(-half, half, n), np.full(n, y)]))
    return [line for line in lines if np.ptp(line, axis=0).max() > 0]


def draw_workspace(
    ax: Axes,
    mapping: Mapping | None,
    arm_length_m: float,
    *,
    colour: str,
    label: str,
) -> None:
    """Semicircle and grid, mapped by ``mapping`` (or as they are when ``None``)."""

    def f(xy: FloatArray) -> FloatArray:
        return xy if mapping is None else mapping.transform(xy)

    outline = f(semicircle_boundary(arm_length_m))
    ax.fill(outline[:, 0], outline[:, 1], color=colour, alpha=0.25, label=label)
    ax.plot(outline[:, 0], outline[:, 1], color=colour, lw=1.5)
    for line in grid_lines(arm_length_m):
        mapped = f(line)
        ax.plot(mapped[:, 0], mapped[:, 1], color=colour, lw=0.6)


def plot_warped_workspace(
    mapping: MappingModel,
    arm_length_m: float,
    path: str | Path,
    *,
    robot: RobotWorkspace | None = None,
    title: str | None = None,
) -> Path:
    """Write the figure (PNG or any matplotlib format) to ``path``; returns the path."""
    fig = Figure(figsize=(7, 5.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    draw_workspace(ax, None, arm_length_m, colour=HUMAN_COLOUR, label="human workspace")
    draw_workspace(ax, mapping, arm_length_m, colour=MAPPED_COLOUR, label="mapped to robot")
    if robot is not None and robot.boundary_xy_m is not None:
        b = robot.boundary_xy_m
        ax.plot(b[:, 0], b[:, 1], color=ROBOT_COLOUR, lw=2, label=f"{robot.name} workspace")
    ax.plot([0], [0], "k+", ms=10)
    ax.set_aspect("equal")
    ax.set_xlabel("x: lateral, + to the right [m]")
    ax.set_ylabel("y: forward [m]")
    ax.set_title(title or f"{mapping.name} mapping, arm length {arm_length_m:.2f} m")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.2)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=120)
    return out


def plot_mapping_panels(
    mappings: dict[str, Mapping],
    arm_length_m: float,
    path: str | Path,
    *,
    robot: RobotWorkspace | None = None,
) -> Path:
    """Fig. 3.1's layout: the human workspace, then its image under each mapping, stacked."""
    n = len(mappings) + 1
    fig = Figure(figsize=(5.5, 3.2 * n))
    FigureCanvasAgg(fig)
    axes = fig.subplots(n, 1, sharex=True)
    draw_workspace(axes[0], None, arm_length_m, colour=HUMAN_COLOUR, label="human workspace")
    axes[0].set_title(f"human workspace, arm length {arm_length_m:.2f} m", fontsize=10)
    for ax, (name, mapping) in zip(axes[1:], mappings.items(), strict=True):
        draw_workspace(ax, mapping, arm_length_m, colour=MAPPED_COLOUR, label=name)
        if robot is not None and robot.boundary_xy_m is not None:
            b = robot.boundary_xy_m
            ax.plot(b[:, 0], b[:, 1], color=ROBOT_COLOUR, lw=1.5, label=f"{robot.name} workspace")
        ax.set_title(name, fontsize=10)
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_ylabel("y: forward [m]")
        ax.grid(alpha=0.2)
    axes[-1].set_xlabel("x: lateral, + to the right [m]")
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    return out


__all__ = ["draw_workspace", "grid_lines", "plot_mapping_panels", "plot_warped_workspace"]
