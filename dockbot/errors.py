"""The one exception type that dockbot raises for bad input.

Entry points catch :class:`DockbotError` and print its message alone (no traceback), so every message
must name the problem and the file, key or value that caused it.
"""


class DockbotError(RuntimeError):
    """A user-facing error: bad config, missing or corrupt checkpoint, bad starts file, ..."""


class TrainingDiverged(DockbotError):
    """Training left the finite numbers (rates too high). In a sweep this is a result, not a crash."""
