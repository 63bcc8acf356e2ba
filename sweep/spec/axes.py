"""One axis of a sweep's grid, validated before its values exist: a list, a scalar or a
``{start, stop, num, log}`` table, each value by the model's rule for its parameter
(``sweep.params``) and strictly increasing; a long table axis is built only once the limits
(``sweep.spec.limits``) have seen its length."""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Integral

import numpy as np

from sweep import params
from sweep.spec.limits import axis_sample


@dataclass(frozen=True)
class AxisPlan:
    """A validated grid axis before its values exist: a long ``{start, stop, num}`` axis is
    only built once the limits (``sweep.spec.limits``) have seen its length."""

    name: str
    length: int
    values: np.ndarray | None  # a list (or scalar) axis: its values
    table: tuple[float, float, bool] | None  # a table axis: (start, stop, log)

    def build(self, num: int | None = None) -> np.ndarray:
        """The axis' values (``num`` of them with the same rule, for a sample)."""
        if self.values is not None:
            return self.values
        start, stop, log = self.table
        num = self.length if num is None else num
        return np.geomspace(start, stop, num) if log else np.linspace(start, stop, num)

    def sample(self) -> np.ndarray:
        return axis_sample(self.values, self.length, self.build)


# the most values of a table axis: an int64 (the limits then refuse far fewer points, with
# the sweep's estimate); beyond it the count no longer fits the arrays that index points
MAX_NUM = 2**63 - 1


def plan_axis(name: str, value: object) -> AxisPlan:
    """Validate an axis given as a list, a scalar or {start, stop, num, log}, building
    nothing: every value obeys the model's rule for ``name`` and the axis increases."""
    if isinstance(value, dict):
        allowed = {"start", "stop", "num", "log"}
        unknown = set(value) - allowed
        if unknown or not {"start", "stop", "num"} <= set(value):
            raise ValueError(
                f"grid axis {name} as a table needs start, stop, num (and optional log), "
                f"got keys {sorted(value)}"
            )
        start = params.check_real(name, value["start"])
        stop = params.check_real(name, value["stop"])
        num = value["num"]
        if isinstance(num, bool) or not isinstance(num, Integral) or not 1 <= num <= MAX_NUM:
            big = isinstance(num, Integral) and abs(num) >= 10**20  # its digits, not a float
            shown = f"an integer of {len(str(abs(int(num))))} digits" if big else repr(num)
            raise ValueError(
                f"grid axis {name}: num must be an integer from 1 to 2**63 - 1 "
                f"(9.2e18; a limit refuses far fewer points first), got {shown}"
            )
        log = value.get("log", False)
        if not isinstance(log, bool):
            raise ValueError(f"grid axis {name}: log must be true or false, got {log!r}")
        if log and (start <= 0 or stop <= 0):
            raise ValueError(
                f"grid axis {name}: a log axis needs start, stop > 0, got {start!r}, {stop!r}"
            )
        if num == 1 and start != stop:
            raise ValueError(
                f"grid axis {name}: a table with num = 1 is the one value start = stop, got "
                f"start = {start!r}, stop = {stop!r} (give num >= 2, or the value alone)"
            )
        if num > 1 and not start < stop:
            raise ValueError(
                f"grid axis {name} must be strictly increasing: a table with num > 1 needs "
                f"start < stop, got start = {start!r}, stop = {stop!r}"
            )
        # the rules are intervals, so the ends obeying them (checked above) covers every value
        return AxisPlan(name, int(num), None, (start, stop, log))
    if isinstance(value, (str, bytes)):
        raise ValueError(f"grid axis {name} must be a number, a list or a table, got {value!r}")
    values = np.atleast_1d(np.asarray(value, dtype=object))
    if values.ndim != 1:
        raise ValueError(f"grid axis {name} must be one-dimensional, got shape {values.shape}")
    if values.size == 0:
        raise ValueError(f"grid axis {name} is empty; give at least one value")
    values = np.array([params.check_real(name, v) for v in values], dtype=float)
    check_increasing(name, values)
    return AxisPlan(name, values.size, values, None)


def check_increasing(name: str, values: np.ndarray) -> None:
    if values.size > 1 and not np.all(np.diff(values) > 0):
        shown = values.tolist() if values.size <= 20 else f"{values.size} values"
        raise ValueError(f"grid axis {name} must be strictly increasing, got {shown!r}")
