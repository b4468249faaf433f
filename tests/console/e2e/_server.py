"""Start and stop `teleoplab console` as a person does: a subprocess, its printed address."""

from __future__ import annotations

import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, urlsplit

import pytest

import teleoplab

SERVER_START_TIMEOUT_S = 30.0
SERVER_STOP_TIMEOUT_S = 10.0
_ADDRESS = re.compile(r"http://[0-9A-Za-z.\-]+:\d+/?\S*")
_SRC = Path(teleoplab.__file__).resolve().parents[1]


@dataclass
class ConsoleServer:
    """A running `teleoplab console`: its printed address, output so far and --out folder."""

    proc: subprocess.Popen[str]
    address: str
    host: str
    port: int
    out_dir: Path
    token: str | None
    output: list[str]

    @property
    def base(self) -> str:
        return f"http://{self.host}:{self.port}"

    def url(self, path: str = "/", *, with_token: bool = True) -> str:
        """An address on this server, carrying the token when the server wants one."""
        if not with_token or self.token is None:
            return self.base + path
        sep = "&" if "?" in path else "?"
        return f"{self.base}{path}{sep}token={self.token}"

    def text(self) -> str:
        return "".join(self.output)


def _pump(stream: Any, lines: list[str], q: queue.Queue[str]) -> None:
    for line in stream:
        lines.append(line)
        q.put(line)


def start_server(out_dir: Path, extra_args: list[str]) -> ConsoleServer:
    env = dict(os.environ)
    # The subprocess must run this checkout's teleoplab, as the tests' pythonpath does.
    env["PYTHONPATH"] = os.pathsep.join([str(_SRC), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.setdefault("MPLBACKEND", "Agg")
    env.setdefault("LSLAPICFG", str(_SRC / "teleoplab" / "runtime" / "lsl_api.cfg"))
    env["PYTHONUNBUFFERED"] = "1"
    cmd = [sys.executable, "-m", "teleoplab", "console", "--port", "0"]  # the OS picks
    cmd += ["--out", str(out_dir), *extra_args]
    if "--host" not in extra_args:
        cmd += ["--host", "127.0.0.1"]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
    )
    lines: list[str] = []
    q: queue.Queue[str] = queue.Queue()
    threading.Thread(target=_pump, args=(proc.stdout, lines, q), daemon=True).start()
    deadline = time.monotonic() + SERVER_START_TIMEOUT_S
    while time.monotonic() < deadline:
        try:
            line = q.get(timeout=0.1)
        except queue.Empty:
            if proc.poll() is not None:
                break
            continue
        match = _ADDRESS.search(line)
        if match and urlsplit(match.group(0)).port:
            address = match.group(0)
            port = int(urlsplit(address).port or 0)
            token = parse_qs(urlsplit(address).query).get("token", [None])[0]
            host = urlsplit(address).hostname or "127.0.0.1"
            return ConsoleServer(proc, address, host, port, out_dir, token, lines)
    stop_server(proc)
    pytest.fail(f"`{' '.join(cmd)}` printed no address:\n{''.join(lines)}")


def stop_server(proc: subprocess.Popen[str]) -> int | None:
    """Ctrl-C first (the server closes its logs), then kill; returns the exit code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=SERVER_STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=SERVER_STOP_TIMEOUT_S)
    return proc.returncode
