"""``teleoplab ros twin``: the PR2 twin node, over ROS 1 or (``--ros2``) ROS 2 (docs/ros.md)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    from teleoplab.runtime.ros1.twin_link import TwinLink

ros_app = typer.Typer(help="ROS: the PR2 twin node (docs/ros.md).", no_args_is_help=True)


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
    ros2: Annotated[
        bool,
        typer.Option(
            "--ros2",
            help="Serve over ROS 2's DDS (Cyclone DDS, ROS_DOMAIN_ID, loopback) instead of ROS "
            "1: for the ros2 backends; no roscore.",
        ),
    ] = False,
    namespace: Annotated[
        str,
        typer.Option(help="ROS 2: every topic under this namespace (ROS 1: ROS_NAMESPACE)."),
    ] = "",
    rt_priority: Annotated[
        int | None,
        typer.Option(
            help="Run the twin (its tick and its transport's threads) under SCHED_FIFO at this "
            "priority (Linux, root), as the PR2 runs its controllers."
        ),
    ] = None,
) -> None:
    """Serve the PR2's topics from teleoplab's MuJoCo PR2 (an arm, the gripper scene) at the
    PR2's rates: joint_states, the arm's controller (r_arm_controller/command, or
    r_cart/command_pose, command_posture, state and state/x_desi),
    r_gripper_controller/command and state, pressure/ and accelerometer/r_gripper_motor. Needs
    a ROS master (roscore), or with --ros2 Cyclone DDS."""
    from teleoplab.runtime.ros1.twin import PR2Twin
    from teleoplab.runtime.ros1.twin_arms import TWIN_ARMS

    link = _link(ros2, namespace)  # before anything is built: say how to install ROS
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
        link=link,
        rt_priority=rt_priority,
    )
    typer.echo(f"PR2 twin: serving the PR2's topics over {link.name} at 1 kHz (Ctrl-C stops)",
               err=True)  # fmt: skip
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


def _link(ros2: bool, namespace: str) -> TwinLink:
    """The twin's transport, after checking it can be used."""
    if not ros2:
        from teleoplab.runtime.ros1.messages import require_ros
        from teleoplab.runtime.ros1.twin_link import Ros1Link

        if namespace:
            raise typer.BadParameter("over ROS 1 set ROS_NAMESPACE", param_hint="--namespace")
        require_ros()
        return Ros1Link()
    from teleoplab.runtime.ros2.dds import require_dds
    from teleoplab.runtime.ros2.twin_link import DdsLink

    require_dds()

    def announce(name: str, value: object) -> None:  # ROS 2 has no parameter server
        if name.endswith("workspace_m"):
            box = ",".join(f"{v:g}" for pair in value for v in pair)  # type: ignore[attr-defined]
            typer.echo(f"PR2 twin: robot.ros2_cartesian needs -o robot.workspace_m={box}", err=True)

    return DdsLink(namespace, announce)


def register(parent: typer.Typer) -> None:
    parent.add_typer(ros_app, name="ros")
