"""Errors of the sweep layer that are not bad input (bad input raises ``ValueError``)."""

__all__ = ["LimitError", "SimulationError", "SweepError"]


class SweepError(RuntimeError):
    """A sweep could not go on: its store cannot be written or is in use, its scheduler does
    not answer or has no workers. The message names the path or address, says what was
    tried and what is kept, and how to go on."""


class LimitError(ValueError):
    """A sweep or run refused before any work because an estimate exceeds a limit."""


class SimulationError(RuntimeError):
    """A run the kernel stopped or refused; ``status`` is the kernel's code."""

    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.status = code
