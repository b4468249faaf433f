"""``teleoplab ros twin``: the PR2 twin node (docs/ros.md)."""

from __future__ import annotations

from typing import Annotated

import typer

ros_app = typer.Typer(help="ROS 1: the PR2 twin node (docs/ros.md).", no_args_is_help=True)


@ros_app.command()
def twin(
    duration: Annotated[
        float | None, typer.Option(help="Seconds to serve (default: until Ctrl-C).")
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the simulated sensors.")] = 0,
    object_name: Annotated[
        str, typer.Option("--object", help="What the gripper holds: block or cup.")
    ] = "block",
    accelerometer: Annotated[
        bool, typer.Option(help="Serve accelerometer/r_gripper_motor (1 kHz).")
    ] = True,
    pressure: Annotated[
        bool, typer.Option(help="Serve pressure/r_gripper_motor (24.4 Hz).")
    ] = True,
    robot: Annotated[
        str,
        typer.Option(
            help="The arm: planar (r_arm_controller, chapters 2-3), cartesian (the JT "
            "Cartesian controller's r_cart topics on chapter 5's slides) or pr2-arm (the "
            "PR2's seven-joint right arm under its JT Cartesian controller, r_cart)."
        ),
    ] = "planar",
    foxglove: Annotated[
        int | None,
        typer.Option(
            "--foxglove",
            metavar="PORT",
            help="Serve the twin's scene live to a Foxglove viewer on ws://127.0.0.1:PORT "
            "(0: a free port; docs/foxglove.md).",
        ),
    ] = None,
    spin_s: Annotated[
        float,
        typer.Option(help="Spin this long before each deadline (0: sleep only: a busy machine)."),
    ] = 6e-4,
    rt_priority: Annotated[
        int | None,
        typer.Option(
            help="Run the twin (its tick and rospy's threads) under SCHED_FIFO at this "
            "priority (Linux, root), as the PR2 runs its controllers."
        ),
    ] = None,
) -> None:
    """Serve the PR2's topics from teleoplab's MuJoCo PR2 (an arm, the gripper scene) at the
    PR2's rates: joint_states, the arm's controller (r_arm_controller/command, or
    r_cart/command_pose, command_posture, state and state/x_desi),
    r_gripper_controller/command and state, pressure/ and accelerometer/r_gripper_motor. Needs
    a ROS master (roscore)."""
    from teleoplab.runtime.ros1.messages import require_ros
    from teleoplab.runtime.ros1.twin import PR2Twin
    from teleoplab.runtime.ros1.twin_arms import TWIN_ARMS

    require_ros()  # before anything is built: say how to install ROS, not that it serves
    if foxglove is not None and not 0 <= foxglove < 65536:
        raise typer.BadParameter(f"a port in [0, 65535], got {foxglove}", param_hint="--foxglove")
    if rt_priority is not None and not 1 <= rt_priority <= 99:
        raise typer.BadParameter(f"in 1..99, got {rt_priority}", param_hint="--rt-priority")
    if robot not in TWIN_ARMS:
        raise typer.BadParameter(
            f"one of {', '.join(TWIN_ARMS)}, got {robot!r}", param_hint="--robot"
        )
    node = PR2Twin(
        seed=seed,
        object_name=object_name,
        accelerometer=accelerometer,
        pressure=pressure,
        spin_s=spin_s,
        robot=robot,
        foxglove_port=foxglove,
        rt_priority=rt_priority,
    )
    typer.echo("PR2 twin: serving the PR2's topics at 1 kHz (Ctrl-C stops)", err=True)
    if node.view is not None:
        typer.echo(f"PR2 twin: Foxglove view on ws://127.0.0.1:{node.view.port}", err=True)
    try:
        stats = node.run(duration)
    except KeyboardInterrupt:
        node.stop()
        stats = node.stats
    typer.echo(
        f"PR2 twin: {stats.ticks} ticks, {stats.late_ticks} over a period late "
        f"(worst {stats.worst_late_s * 1e3:.2f} ms), {stats.skipped_ticks} skipped, "
        f"{stats.arm_commands} arm and "
        f"{stats.gripper_commands} gripper commands, {stats.pressure_frames} pressure frames; "
        f"{stats.ticks / max(stats.elapsed_s, 1e-9):.1f} ticks/s over {stats.elapsed_s:.1f} s, "
        f"{stats.missed_messages} messages a subscriber could not take",
        err=True,
    )


def register(parent: typer.Typer) -> None:
    parent.add_typer(ros_app, name="ros")
