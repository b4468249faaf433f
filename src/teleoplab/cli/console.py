"""``teleoplab console``: the operator console in the browser."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from teleoplab.cli._errors import fail


def console(
    port: Annotated[int, typer.Option(help="TCP port (0: any free port).")] = 8765,
    host: Annotated[
        str,
        typer.Option(
            help="Address to listen on. 127.0.0.1 (default) is this machine only; any other "
            "address requires a token, printed at start-up."
        ),
    ] = "127.0.0.1",
    out: Annotated[
        Path, typer.Option(help="Folder for the session logs, figures and results.")
    ] = Path("console-sessions"),
    token: Annotated[
        str | None,
        typer.Option(
            help="Token the page must present when --host is not the loopback (default: a "
            "random one)."
        ),
    ] = None,
    mapping: Annotated[
        list[Path] | None,
        typer.Option(
            help="Saved mapping JSON the person may choose (repeatable; named by file stem)."
        ),
    ] = None,
    rt_priority: Annotated[
        int,
        typer.Option(
            help="Run the server and its 1 kHz loop under SCHED_FIFO at this priority (Linux, "
            "root or CAP_SYS_NICE; without the permission it says so and runs without). On a "
            "busy machine they otherwise wait behind other work, the loop loses ticks and the "
            "safety supervisor stops the robot. 0: ordinary scheduling."
        ),
    ] = 50,
    protocol: Annotated[
        Path | None,
        typer.Option(
            help="JSON file of default options per activity, e.g. "
            '{"targeting": {"n_sets": 1, "targets_per_set": 10}, "calibration": {"loops": 2}} '
            "(docs/console.md lists them); the page's own choices override them."
        ),
    ] = None,
    open_browser: Annotated[
        bool, typer.Option("--open/--no-open", help="Open the address in the default browser.")
    ] = False,
    foxglove_port: Annotated[
        int | None,
        typer.Option(
            help="Serve each activity live to Foxglove on ws://127.0.0.1:PORT (the 3-D view "
            "of docs/foxglove.md; e.g. 8766, as the console itself takes 8765). Default: off."
        ),
    ] = None,
) -> None:
    """Start the operator console: a local web server whose page lets a real person
    calibrate, teleoperate and run the targeting study with a mouse, pen or touch screen
    (or an LSL hand stream).

    The page only sends pointer samples and draws what the server sends: the server runs the
    same runtime as `teleoplab run` (mapping, safety supervisor, MuJoCo arm, 1 kHz, wall
    clock) and writes every activity as a session log under --out. Stop with Ctrl-C.
    """
    import asyncio

    from teleoplab.console.server import is_loopback

    if not 0 <= port <= 65535:
        raise fail(f"--port must be in 0..65535, got {port}")
    if token is not None and len(token) < 8:
        raise fail("--token must be at least 8 characters")
    if is_loopback(host) and token is not None:
        typer.echo("note: --token is not needed on the loopback; it is checked anyway")
    if not 0 <= rt_priority <= 99:
        raise fail(f"--rt-priority must be in 0..99, got {rt_priority}")
    from teleoplab.console.activities.base import load_protocol
    from teleoplab.errors import TeleoplabError
    from teleoplab.mapping import load_mapping

    try:
        defaults = load_protocol(protocol) if protocol is not None else {}
        for path in mapping or []:
            load_mapping(path)  # a bad --mapping file is refused before serving
    except TeleoplabError as exc:
        raise fail(str(exc)) from None
    granted = _realtime(rt_priority) if rt_priority else False
    try:
        asyncio.run(
            _serve(
                host,
                port,
                out,
                token,
                mapping or [],
                open_browser,
                rt_priority if granted else None,
                defaults,
                foxglove_port,
            )
        )
    except KeyboardInterrupt:
        typer.echo("console stopped")
    except OSError as exc:
        raise fail(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None


async def _serve(
    host: str,
    port: int,
    out: Path,
    token: str | None,
    mappings: list[Path],
    open_browser: bool,
    rt_priority: int | None,
    protocol: dict[str, dict[str, Any]],
    foxglove_port: int | None = None,
) -> None:
    from teleoplab.console.hub import ConsoleHub
    from teleoplab.console.server import serve_forever, start_console
    from teleoplab.mapping import load_mapping

    loaded = {path.stem: load_mapping(path) for path in mappings}
    out.mkdir(parents=True, exist_ok=True)
    hub = ConsoleHub(
        out,
        mappings=loaded,
        rt_priority=rt_priority,
        protocol=protocol,
        foxglove_port=foxglove_port,
    )
    console = await start_console(hub, host=host, port=port, token=token)
    if console.security.token is not None and token is None:
        typer.echo(f"token: {console.security.token}")
    typer.echo(f"teleoplab console at {console.url}")
    typer.echo(f"session logs in {hub.session_dir}")
    if foxglove_port is not None:
        typer.echo(f"Foxglove live view of each activity: ws://127.0.0.1:{foxglove_port}")
    sys.stdout.flush()  # whoever started us (a script, a test) waits for the address
    if open_browser:
        import webbrowser

        webbrowser.open(console.url)
    await serve_forever(console)


def _realtime(priority: int) -> bool:
    """The whole server under SCHED_FIFO: the page's samples pass through its asyncio thread
    on their way to the loop, so on a busy machine it must not wait behind other processes
    (the loop thread inherits the policy). Nothing in the server spins: both threads sleep
    between events, and Linux caps real-time threads at 95 % of a core."""
    import os

    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (AttributeError, OSError) as exc:
        typer.echo(f"note: real-time priority {priority} not granted ({exc}); running without")
        return False
    return True


def register(parent: typer.Typer) -> None:
    parent.command("console")(console)
