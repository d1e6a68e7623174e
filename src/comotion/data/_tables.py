"""Demonstrations from CSV and NPZ files, with units converted to SI."""

from __future__ import annotations

import csv
import itertools
import math
import os
import re
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .._errors import FileFormatError, UnknownNameError
from ._demonstration import Demonstration

__all__ = ["MAX_DEMONSTRATION_BYTES", "MAX_DEMONSTRATION_ROWS", "UNITS", "load_csv", "load_npz",
           "to_si"]

MAX_DEMONSTRATION_ROWS = 1_000_000
"""Most samples of a CSV demonstration (83 min at 200 Hz); a longer file is refused."""
MAX_DEMONSTRATION_BYTES = 256 * 1024**2
"""Largest CSV file, and largest uncompressed content of an NPZ file, read as a demonstration."""

# unit as written -> (SI unit, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "s": ("s", 1.0), "ms": ("s", 1e-3), "us": ("s", 1e-6), "ns": ("s", 1e-9),
    "m": ("m", 1.0), "cm": ("m", 1e-2), "mm": ("m", 1e-3), "um": ("m", 1e-6),
    "rad": ("rad", 1.0), "mrad": ("rad", 1e-3), "deg": ("rad", math.pi / 180.0),
    "N": ("N", 1.0), "mN": ("N", 1e-3), "kN": ("N", 1e3),
    "Nm": ("Nm", 1.0), "N m": ("Nm", 1.0), "Nmm": ("Nm", 1e-3), "N mm": ("Nm", 1e-3),
    "m/s": ("m/s", 1.0), "mm/s": ("m/s", 1e-3), "rad/s": ("rad/s", 1.0),
    "deg/s": ("rad/s", math.pi / 180.0), "1": ("1", 1.0), "": ("1", 1.0),
}
_HEADER = re.compile(r"^\s*(?P<name>[^\[\]]*?)\s*(?:\[(?P<unit>[^\[\]]*)\])?\s*$")


def to_si(unit: str, what: str) -> tuple[str, float]:
    """SI unit and conversion factor of ``unit``; ``what`` names the column in errors."""
    try:
        return UNITS[unit.strip()]
    except KeyError:
        known = ", ".join(sorted(u for u in UNITS if u))
        raise UnknownNameError(f"unknown unit {unit!r} of {what}; known units: {known}") from None


def _parse_header(fields: Sequence[str], path: Path) -> tuple[list[str], list[str]]:
    names, units = [], []
    for field in fields:
        match = _HEADER.match(field)
        if match is None or not match["name"]:
            raise FileFormatError(f"CSV file {path} has a malformed header field {field!r}")
        names.append(match["name"])
        units.append(match["unit"] if match["unit"] is not None else "")
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise FileFormatError(f"CSV file {path} has duplicate columns {duplicates}")
    return names, units


def load_csv(
    path: str | os.PathLike[str],
    *,
    time_column: str = "t",
    columns: Sequence[str] | None = None,
    units: Mapping[str, str] | None = None,
) -> Demonstration:
    """Load a demonstration from a CSV file with a header row.

    Header fields are ``name [unit]`` (e.g. ``t [s]``, ``x [mm]``, ``qw``); a field without a
    unit is dimensionless unless ``units`` gives one. Values are converted to SI (see
    :data:`UNITS`).

    Parameters
    ----------
    path : path-like
    time_column : str, default="t"
        Name of the time column (strictly increasing).
    columns : sequence of str, optional
        Value columns to load, in this order (default: all but the time column).
    units : mapping of str to str, optional
        Units of columns by name, overriding the header.

    Raises
    ------
    FileFormatError
        Missing file or columns, non-numeric or NaN values, non-increasing time stamps.
    UnknownNameError
        A unit not in :data:`UNITS`.
    """
    path = Path(path)
    try:
        _check_size(path, "CSV", path.stat().st_size)
        with path.open(newline="", encoding="utf-8") as handle:
            rows = list(itertools.islice(csv.reader(handle), MAX_DEMONSTRATION_ROWS + 2))
        if len(rows) > MAX_DEMONSTRATION_ROWS + 1:
            raise FileFormatError(
                f"CSV file {path} has more than {MAX_DEMONSTRATION_ROWS} rows of data, the most a"
                " demonstration may have (resample or cut it first)")
    except FileNotFoundError:
        raise FileFormatError(f"CSV file {path} does not exist") from None
    except (OSError, UnicodeDecodeError, csv.Error) as error:
        raise FileFormatError(f"cannot read CSV file {path}: {error}") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if len(rows) < 3:
        raise FileFormatError(f"CSV file {path} needs a header and at least 2 rows of data")
    names, header_units = _parse_header(rows[0], path)
    wanted = [n for n in names if n != time_column] if columns is None else list(columns)
    missing = [n for n in [time_column, *wanted] if n not in names]
    if missing:
        raise FileFormatError(
            f"CSV file {path} has no column {missing[0]!r}; it has: {', '.join(names)}"
        )
    unit_of = dict(zip(names, header_units, strict=True)) | dict(units or {})
    index = [names.index(n) for n in [time_column, *wanted]]
    data = _numeric_rows(rows[1:], index, [time_column, *wanted], path)
    factors, si_units = [], []
    for name in [time_column, *wanted]:
        si, factor = to_si(unit_of[name], f"column {name!r}")
        factors.append(factor)
        si_units.append(si)
    if si_units[0] != "s":
        raise FileFormatError(
            f"CSV file {path}: time column {time_column!r} must be in a time unit, got"
            f" {unit_of[time_column]!r}"
        )
    data = data * np.asarray(factors)
    _check_clock(data[:, 0], path)
    return Demonstration(data[:, 0], data[:, 1:], tuple(wanted), tuple(si_units[1:]),
                         f"{path} ({', '.join(wanted)})")


def _numeric_rows(rows: list[list[str]], index: list[int], names: list[str],
                  path: Path) -> np.ndarray:
    data = np.empty((len(rows), len(index)))
    for r, row in enumerate(rows):
        line = r + 2  # 1-based, after the header
        for c, (i, name) in enumerate(zip(index, names, strict=True)):
            cell = row[i].strip() if i < len(row) else ""
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise FileFormatError(
                    f"CSV file {path} line {line}: column {name!r} is {cell!r}, not a finite"
                    " number"
                )
            data[r, c] = value
    return data


def _check_size(path: Path, kind: str, size: int) -> None:
    if size > MAX_DEMONSTRATION_BYTES:
        raise FileFormatError(
            f"{kind} file {path} holds {size} bytes, more than the {MAX_DEMONSTRATION_BYTES} a"
            " demonstration may have (resample or cut it first)")


def _describe(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def _check_clock(T: np.ndarray, path: Path) -> None:
    steps = np.diff(T)
    bad = np.flatnonzero(steps <= 0.0)
    if len(bad):
        k = int(bad[0]) + 1
        what = "repeats" if steps[k - 1] == 0.0 else "goes back from"
        raise FileFormatError(
            f"CSV file {path} line {k + 2}: time stamp {T[k]:.9g} s {what}"
            f" {T[k - 1]:.9g} s; time must be strictly increasing"
        )


def load_npz(path: str | os.PathLike[str], *, columns: Sequence[str] | None = None
             ) -> Demonstration:
    """Load a demonstration from an NPZ file with arrays ``T`` (s) and ``Y`` (SI units).

    Optional string arrays ``columns`` and ``units`` name the columns of ``Y`` (default
    ``y0, y1, ...`` and dimensionless); ``columns`` selects some of them.
    """
    path = Path(path)
    try:
        archive = np.load(path, allow_pickle=False)
        if not isinstance(archive, np.lib.npyio.NpzFile):
            raise FileFormatError(f"NPZ file {path} is a single array, not an NPZ archive")
        with archive:
            _check_size(path, "NPZ", sum(i.file_size for i in archive.zip.infolist()))
            arrays = {k: archive[k] for k in archive.files}
    except FileNotFoundError:
        raise FileFormatError(f"NPZ file {path} does not exist") from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zipfile.LargeZipFile) as error:
        if isinstance(error, FileFormatError):
            raise
        raise FileFormatError(f"cannot read NPZ file {path}: {_describe(error)}") from None
    missing = [k for k in ("T", "Y") if k not in arrays]
    if missing:
        raise FileFormatError(
            f"NPZ file {path} has no array {missing[0]!r}; it has: {', '.join(sorted(arrays))}"
        )
    Y = np.asarray(arrays["Y"], dtype=np.float64)
    Y = Y[:, np.newaxis] if Y.ndim == 1 else Y
    names = tuple(str(c) for c in arrays.get("columns", [f"y{j}" for j in range(Y.shape[1])]))
    units = tuple(str(u) for u in arrays.get("units", ["1"] * Y.shape[1]))
    T = np.asarray(arrays["T"], dtype=np.float64)
    if not (np.all(np.isfinite(T)) and np.all(np.isfinite(Y))):
        raise FileFormatError(f"NPZ file {path} holds NaN or inf values")
    if T.ndim != 1 or len(T) != len(Y):
        raise FileFormatError(f"NPZ file {path}: T must be 1-D with one entry per row of Y")
    _check_clock(T, path)
    demo = Demonstration(T, Y, names, units, str(path))
    return demo if columns is None else demo.select(list(columns))
