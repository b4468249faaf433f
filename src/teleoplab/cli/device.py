"""``teleoplab device emulate``: the wearable haptic gripper on a pseudo-terminal.

The emulator speaks docs/device-protocol.md with the MuJoCo device model behind it
(:mod:`teleoplab.runtime.serial_link.emulator`), so a lab without the hardware runs
``teleoplab run --haptic-device serial --port PORT`` against the exact bytes a device sees.
"""

from __future__ import annotations

from typing import Annotated

import typer

device_app = typer.Typer(
    help="The wearable haptic device on USB serial (docs/device-protocol.md).",
    no_args_is_help=True,
)


@device_app.command("emulate")
def emulate(
    duration: Annotated[
        float | None, typer.Option(help="Seconds to serve; default: until Ctrl-C.")
    ] = None,
    protocol_version: Annotated[
        int | None,
        typer.Option(help="Speak this protocol version (a drill for a mismatched device)."),
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the simulated wearer's scene.")] = 0,
) -> None:
    """Emulate the device on a pseudo-terminal and print the port to open.

    Behind the port: the reference firmware's logic (handshake, watchdog, the limits of
    4.2.2) in front of the MuJoCo device plant worn by a simulated operator who pinches and
    releases. Stop it with Ctrl-C.
    """
    import time

    from teleoplab.runtime.serial_link.emulator import DeviceEmulator
    from teleoplab.runtime.serial_link.protocol import PROTOCOL_VERSION

    version = PROTOCOL_VERSION if protocol_version is None else protocol_version
    with DeviceEmulator(version=version, seed=seed) as emulator:
        typer.echo(f"port: {emulator.port}")
        typer.echo(
            f"teleoplab run --haptic-device serial --port {emulator.port} --log session.mcap",
            err=True,
        )
        try:
            if duration is None:
                while True:
                    time.sleep(3600)
            time.sleep(duration)
        except KeyboardInterrupt:
            pass
        fw = emulator.firmware
        typer.echo(f"served {fw.commands} commands ({fw.rx_gaps} missing)", err=True)


def register(parent: typer.Typer) -> None:
    parent.add_typer(device_app, name="device")
