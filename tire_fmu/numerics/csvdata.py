"""Reading small numeric CSV files (road profiles, run-out traces) with clear errors."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np


def read_numeric_csv(path: str | Path, columns: tuple[int, ...] | None, error: type[Exception],
                     what: str) -> np.ndarray:
    """Read numeric rows of a CSV file; a first header row and ``#`` comment lines are skipped.

    Args:
        path: file path.
        columns: the number of columns accepted (e.g. ``(2,)`` or ``(1, 2)``); None accepts any.
        error: exception class raised on a problem (e.g. RoadError), with a message naming file and row.
        what: what the file holds, for the messages (e.g. "road profile").

    Returns:
        Array of shape (rows, columns).
    """
    path = Path(path)
    if not path.is_file():
        raise error(f"{what} file {str(path)!r} does not exist")
    rows = []
    with path.open(newline="") as fh:
        for i, row in enumerate(csv.reader(fh)):
            if not row or row[0].strip().startswith("#"):
                continue
            try:
                values = [float(x) for x in row]
            except ValueError:
                if i == 0 and not rows:
                    continue  # header
                raise error(f"{path}: row {i + 1} is not numeric: {row!r}") from None
            if columns is not None and len(values) not in columns:
                raise error(f"{path}: row {i + 1} has {len(values)} columns, expected {' or '.join(map(str, columns))}")
            rows.append(values)
    if not rows:
        raise error(f"{path}: no data rows")
    if len({len(r) for r in rows}) != 1:
        raise error(f"{path}: rows have different numbers of columns")
    return np.array(rows)
