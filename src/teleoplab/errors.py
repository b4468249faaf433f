"""One error tree for teleoplab.

Every error subclasses :class:`TeleoplabError` *and* the built-in it refines, so callers can
catch either ``teleoplab.errors.InputError`` or plain ``ValueError``. Messages say what was
wrong and what to do about it.
"""

from __future__ import annotations


class TeleoplabError(Exception):
    """Base of every error raised on purpose by teleoplab."""


class InputError(TeleoplabError, ValueError):
    """Input data has the wrong shape, non-finite values, wrong units or too few samples."""


class UnitsError(InputError):
    """Values look like they are in other units than declared (e.g. mm where m is declared)."""


class ConfigError(TeleoplabError, ValueError):
    """A parameter or configuration is invalid (unknown name, unstable gain, bad design)."""


class NotFittedError(TeleoplabError, RuntimeError):
    """An estimator was used before ``fit``."""


class FitError(TeleoplabError, RuntimeError):
    """A fit could not be computed or its result was refused (e.g. a mapping that folds)."""


class FileFormatError(TeleoplabError, ValueError):
    """A file is corrupt, truncated, of a future version or missing required content."""


class OutputError(TeleoplabError, OSError):
    """An output cannot be written: it exists (and no overwrite was asked), its folder is
    missing or read-only, the name is a folder, or the disk is full."""


class DeviceError(TeleoplabError, RuntimeError):
    """A device or backend failed to connect, read or command."""


class SimulationError(TeleoplabError, RuntimeError):
    """The physics went unstable or a simulated scene is inconsistent."""


class SafeStopError(TeleoplabError, RuntimeError):
    """A running session failed (an exception in a tick, its log lost) and was stopped safely:
    the robot ramped to a stop and the haptic device made safe before this was raised.
    ``result`` is what the run did up to the stop (a ``RunResult``), ``reason`` why."""

    def __init__(self, message: str, *, reason: str, result: object = None) -> None:
        super().__init__(message)
        self.reason = reason
        self.result = result


__all__ = [
    "ConfigError",
    "DeviceError",
    "FileFormatError",
    "FitError",
    "InputError",
    "NotFittedError",
    "OutputError",
    "SafeStopError",
    "SimulationError",
    "TeleoplabError",
    "UnitsError",
]
