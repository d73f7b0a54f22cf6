"""Result rows: one row per solve, their Arrow schema, and atomic Parquet files.

Each row records what was solved (grasp, contact model, method variant, Table 2 direction
1..18, magnitude index and magnitude [N], the load wrench g [N, N m]), what came out
(status, forces lambda in contact frames stacked [l_n, l_t, l_o(, l_m)] per contact [N, N m],
objective, iterations), how long the solver took (``solve_time`` [s], the only column that
may differ between two runs of the same settings) and the residuals against the EXACT
constraints (``Solution.residuals()``):

    equilibrium_error    = ||G lambda + g||_inf                       [N, N m]
    equilibrium_relative = equilibrium_error / max(1, |g|_inf, |lambda|_inf)
    cone_margin          = min_i margin of contact i in its exact cone [N] (>= 0 inside)
    torque_violation     = worst excess of J^T lambda over its limits  [N m] (0 within)
    normal_violation     = worst shortfall of l_n below f_min          [N]

Rows of solves without an answer carry NaN forces and residuals.  ``segments`` is n_s for
``linear`` and 0 for the other methods.  Run metadata (settings, wall time, executor, host)
goes into the file's key-value metadata, not into rows, so equal settings give equal rows.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InputError
from ..io.atomic import atomic_write, ensure_writable_dir

__all__ = [
    "COLUMNS",
    "METADATA_KEY",
    "SCHEMA",
    "TIME_COLUMNS",
    "empty_columns",
    "read_metadata",
    "read_rows",
    "to_table",
    "write_parquet",
]

SCHEMA = pa.schema(
    [
        pa.field("study_id", pa.string()),
        pa.field("seed", pa.int64()),
        pa.field("graspforce_version", pa.string()),
        pa.field("grasp", pa.string()),
        pa.field("model", pa.string()),
        pa.field("method", pa.string()),
        pa.field("segments", pa.int32()),
        pa.field("variant", pa.string()),
        pa.field("direction", pa.int32()),
        pa.field("magnitude_index", pa.int32()),
        pa.field("magnitude", pa.float64()),
        pa.field("wrench", pa.list_(pa.float64())),
        pa.field("n_contacts", pa.int32()),
        pa.field("found", pa.bool_()),
        pa.field("status", pa.string()),
        pa.field("reason", pa.string()),
        pa.field("solve_time", pa.float64()),
        pa.field("iterations", pa.int32()),
        pa.field("objective", pa.float64()),
        pa.field("forces", pa.list_(pa.float64())),
        pa.field("total_normal_force", pa.float64()),
        pa.field("equilibrium_error", pa.float64()),
        pa.field("equilibrium_relative", pa.float64()),
        pa.field("cone_margin", pa.float64()),
        pa.field("torque_violation", pa.float64()),
        pa.field("normal_violation", pa.float64()),
    ],
    metadata={
        "units": "magnitude N; wrench N, N m; forces N (l_m N m); solve_time s; "
        "equilibrium_error N or N m; cone_margin N; torque_violation N m"
    },
)
COLUMNS = tuple(SCHEMA.names)
#: Columns that measure the machine, not the math: excluded when comparing runs.
TIME_COLUMNS = ("solve_time",)
METADATA_KEY = b"graspforce.study"


def empty_columns() -> dict[str, list[Any]]:
    """A dict of empty lists, one per column (what a worker fills)."""
    return {c: [] for c in COLUMNS}


def to_table(parts: list[dict[str, list[Any]]], metadata: dict[str, Any] | None = None):
    """Concatenate workers' column dicts (in the given order) into one Arrow table."""
    cols: dict[str, list[Any]] = empty_columns()
    for part in parts:
        for c in COLUMNS:
            cols[c].extend(part[c])
    table = pa.Table.from_pydict(cols, schema=SCHEMA)
    if metadata is not None:
        meta = dict(table.schema.metadata or {})
        meta[METADATA_KEY] = json.dumps(metadata, sort_keys=True).encode()
        table = table.replace_schema_metadata(meta)
    return table


def write_parquet(table: pa.Table, path: str | os.PathLike[str]) -> Path:
    """Write ``table`` to ``path`` atomically.

    The file is written to a temporary file in the same directory and moved into place with
    ``os.replace``, so readers see the old file or the complete new one, and a failure (disk
    full, interrupt) leaves no half-written file behind.
    """
    path = Path(path)
    ensure_writable_dir(path.parent)
    return atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def _results_path(path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    if p.is_dir():
        p = p / "results.parquet"
    if not p.is_file():
        raise InputError(
            f"no study results at {str(path)!r}: give a results directory (with "
            "results.parquet, as written by 'graspforce study') or a .parquet file"
        )
    return p


def read_rows(path: str | os.PathLike[str]):
    """The rows of a study (a directory holding ``results.parquet``, or the file) as pandas.

    Raises :class:`InputError` when the file is missing, unreadable or lacks columns.
    """
    p = _results_path(path)
    try:
        table = pq.read_table(p)
    except (OSError, pa.ArrowException) as e:
        raise InputError(f"cannot read study results {str(p)!r}: {e}") from e
    missing = [c for c in COLUMNS if c not in table.column_names]
    if missing:
        raise InputError(f"{str(p)!r} is not a study result file: missing {', '.join(missing)}")
    return table.to_pandas()


def read_metadata(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The run metadata stored with the rows (settings, wall time, executor)."""
    p = _results_path(path)
    meta = pq.read_schema(p).metadata or {}
    raw = meta.get(METADATA_KEY)
    return json.loads(raw) if raw else {}
