"""The exceptions of ebullition.

Every exception the package raises for its own reasons derives from :class:`EbullitionError`:

- :class:`SceneError` (also a :class:`ValueError`): a scene that cannot be read or used, with
  the file, the line and the dotted key, as the command line prints them
  (``tube.toml:12: `lattice.tau`: must be above 0.5``).
- :class:`DivergedError` (also an :class:`ArithmeticError`): a run that diverged, with the
  step, the simulated time, the place (a lattice cell, a grain, a bubble) and the likely cause.
- :class:`CheckpointError` (also an :class:`OSError`): a checkpoint that cannot be read,
  written or resumed from.
- :class:`SimulationError` (also a :class:`RuntimeError`): any other failure of a simulation
  (a scene that is valid key by key but cannot be built, say).

Ctrl-C while a simulation steps raises the built-in :class:`KeyboardInterrupt` after the last
finished step; the simulation steps on from there.
"""

from __future__ import annotations

from typing import Optional, Tuple


class EbullitionError(Exception):
    """The base of every ebullition exception. ``message`` is what went wrong."""

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message


class SceneError(EbullitionError, ValueError):
    """A scene that cannot be read or used.

    Attributes:
        file: the file, preset or other source the scene came from (``"<dict>"`` for
            :meth:`ebullition.Scene.from_dict`).
        line: the 1-based line of the offending key, or ``None`` where it has none (a dict, an
            error of the file as a whole).
        key: the dotted key path, e.g. ``lattice.tau`` or ``bubble[1].radius`` (``""`` when the
            file as a whole is at fault: too large, not UTF-8, not found).
        reason: what is wrong and what is expected, without the location.
    """

    def __init__(self, message: str, file: str, line: Optional[int], key: str, reason: str):
        super().__init__(message)
        self.file = file
        self.line = line
        self.key = key
        self.reason = reason


class DivergedError(EbullitionError, ArithmeticError):
    """A run that diverged. ``step`` is the step that failed, one past the simulation's
    ``step_count``; the simulation keeps what that step left, for inspection, not to step on.

    Attributes:
        step: the fluid step at which it was found.
        time: the simulated time (s).
        place: where, in words (``"cell (12, 40) at (1.25e-3, 4.05e-3) m"``).
        cell: the lattice cell ``(i, j)`` (column, row) where a fluid cell failed, else ``None``.
        position: the centre ``(x, y)`` in metres of that cell, grain, bubble or disk, or
            ``None`` (the grain skeleton as a whole).
        quantity: what was found, with its value (``"Mach 0.412 > limit 0.3"``).
        cause: the likely cause and what to change.
    """

    def __init__(
        self,
        message: str,
        step: int,
        time: float,
        place: str,
        cell: Optional[Tuple[int, int]],
        position: Optional[Tuple[float, float]],
        quantity: str,
        cause: str,
    ):
        super().__init__(message)
        self.step = step
        self.time = time
        self.place = place
        self.cell = cell
        self.position = position
        self.quantity = quantity
        self.cause = cause


class CheckpointError(EbullitionError, OSError):
    """A checkpoint that cannot be read, written or resumed from.

    Attributes:
        file: the checkpoint's path.
    """

    def __init__(self, message: str, file: str):
        EbullitionError.__init__(self, message)
        self.file = file

    def __str__(self) -> str:
        return self.message


class SimulationError(EbullitionError, RuntimeError):
    """A simulation that cannot be built or stepped for a reason other than the above."""


__all__ = [
    "EbullitionError",
    "SceneError",
    "DivergedError",
    "CheckpointError",
    "SimulationError",
]
