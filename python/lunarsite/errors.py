"""lunarsite's exceptions: the library's typed errors, with the same fields.

Every error lunarsite raises derives from :class:`Error`. A scenario, catalog or dispersion
spec that cannot be read raises :class:`ScenarioError` naming the file, the line, the column
and the key, as ``site_decider`` prints them.
"""
from __future__ import annotations


class Error(RuntimeError):
    """Base of every lunarsite error (lunarsite::Error)."""


class ScenarioError(Error):
    """A malformed or invalid scenario, catalog or dispersion spec.

    ``file``, ``line`` and ``column`` (1-based; 0 when no position applies, as for a dict, whose
    ``file`` is ``<dict>`` or ``<vehicle>``), and ``key``, the dotted path of the offending key
    such as ``obstacles[2].circle.radius``.
    """

    def __init__(self, message: str, file: str = "", line: int = 0, column: int = 0, key: str = ""):
        super().__init__(message)
        self.file, self.line, self.column, self.key = file, line, column, key


class InvalidParameter(Error):
    """A parameter out of its valid range; ``field`` names it."""

    def __init__(self, message: str, field: str = ""):
        super().__init__(message)
        self.field = field


class InvalidObstacle(Error):
    """A malformed obstacle; ``index`` is its position in the obstacle list."""

    def __init__(self, message: str, index: int = -1):
        super().__init__(message)
        self.index = index


class LimitExceeded(Error):
    """The planner's size guard: the problem exceeds a configured budget."""


class Cancelled(Error):
    """The caller asked to stop."""
