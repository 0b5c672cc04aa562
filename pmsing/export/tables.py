"""Column tables to CSV (standard library) or Parquet (pandas + pyarrow, optional).

A table is a mapping column name → 1-D array of equal length. CSV numbers are written with
``repr`` — the shortest text that reads back as the same float — so a table read back (pandas,
spreadsheets, pgfplots) carries exactly the values pmsing computed; booleans are 0/1.
"""

from __future__ import annotations

import csv
import os
from typing import Mapping

import numpy as np

from ..files import atomic_path
from .exceptions import ExportError

FORMATS = {".csv": "csv", ".parquet": "parquet"}


def table_format(filename: str | os.PathLike[str]) -> str:
    """"csv" or "parquet" from the file's extension; anything else is an error."""
    extension = os.path.splitext(os.fspath(filename))[1].lower()
    if extension not in FORMATS:
        raise ExportError(f"{filename}: a table is written as .csv or .parquet, not {extension or 'no extension'}")
    return FORMATS[extension]


def write_table(columns: Mapping[str, np.ndarray], filename: str | os.PathLike[str]) -> None:
    """Write the columns (all or nothing) as CSV or Parquet, by the file's extension."""
    kind = table_format(filename)
    names = list(columns)
    arrays = [np.asarray(columns[n]) for n in names]
    if len({a.shape[0] for a in arrays}) > 1:
        raise ExportError("table columns differ in length")
    if kind == "parquet":
        try:
            import pandas as pd
            import pyarrow  # noqa: F401 - pandas' Parquet engine
        except ImportError:
            raise ExportError("Parquet needs pandas and pyarrow (pip install 'pmsing[export]'), or write .csv") from None
        frame = pd.DataFrame({n: a for n, a in zip(names, arrays)})
        with atomic_path(filename, "table") as temporary:
            frame.to_parquet(temporary, index=False)
        return
    with atomic_path(filename, "table") as temporary:
        with open(temporary, "w", newline="", encoding="utf-8") as stream:
            writer = csv.writer(stream)
            writer.writerow(names)
            cells = [a.astype(int).tolist() if a.dtype == bool else a.tolist() for a in arrays]
            for row in zip(*cells):
                writer.writerow([repr(v) if isinstance(v, float) else v for v in row])
