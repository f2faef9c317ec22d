"""A drop's recorded time series: rows of floats under named columns, kept as plain lists.

Writing timeseries.csv needs no pandas (harness/common/files.py `write_rows_csv_atomic` writes
the bytes pandas' `to_csv` would); `frame` builds the DataFrame, importing pandas, for the
users who ask for one (figures, replay, Monte Carlo traces, the browser pages).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from operator import itemgetter
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True)
class TimeSeries:
    """`rows[i][j]` is the value of `columns[j]` at step i (units in the column names)."""

    columns: tuple[str, ...]
    rows: list[list[float]]

    def __len__(self) -> int:
        return len(self.rows)

    def select(self, columns: Sequence[str]) -> list[tuple[float, ...]]:
        """The rows with only `columns`, in that order (KeyError names an unknown one)."""
        where = {name: j for j, name in enumerate(self.columns)}
        pick = itemgetter(*[where[name] for name in columns])
        if len(columns) == 1:  # itemgetter of one index gives the value, not a tuple
            return [(pick(row),) for row in self.rows]
        return [pick(row) for row in self.rows]

    @cached_property
    def frame(self) -> pd.DataFrame:
        """The series as a float DataFrame, built (and pandas imported) on first use."""
        import numpy as np
        import pandas as pd

        return pd.DataFrame(np.asarray(self.rows), columns=list(self.columns))
