"""Response encoders: orjson for JSON (NumPy arrays natively), CSV of trajectories, and an Arrow IPC stream.

The CSV and the Arrow stream carry the trajectories as columns on the shared grid (``t_s``, then
``<method>_<array>``, empty or null after a divergence and between the steps of a fixed-step method coarser
than the grid); the Arrow stream carries everything else of the JSON answer (parameters, system, per-method results
without their arrays, warnings) as JSON in the schema's metadata: the same answer, about a tenth of the
encoding time for 10,001 points.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import orjson
from fastapi.responses import Response

from app.simulation.run import TRUTH_KEY

ORJSON_OPTIONS = orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS
CSV_MEDIA_TYPE = "text/csv"
ARROW_MEDIA_TYPE = "application/vnd.apache.arrow.stream"
STATE_FIELDS = ("x_m", "v_m_per_s")  # first, method by method, in every CSV and Arrow answer
BOOKKEEPING_FIELDS = (  # then, method by method, those the answer carries
    "energy_j",
    "kinetic_energy_j",
    "potential_energy_j",
    "dissipated_energy_j",
    "energy_error_j",
    "spring_force_n",
    "drag_force_n",
)
ARRAY_FIELDS = STATE_FIELDS + BOOKKEEPING_FIELDS
METADATA_PREFIX = "viscospring."  # the schema metadata keys: viscospring.parameters, .system, .results, .warnings


class FastJSONResponse(Response):
    """JSON encoded by orjson, which writes NumPy arrays directly and never emits NaN or Infinity."""

    media_type = "application/json"

    def render(self, content: Any) -> bytes:
        """Encode ``content``; non-finite floats become null, so the body is always valid JSON."""
        return orjson.dumps(content, option=ORJSON_OPTIONS)


def _cell(value: float) -> str:
    return repr(value) if math.isfinite(value) else ""


def on_shared_grid(values: Any, result: dict[str, Any], t_s: np.ndarray) -> np.ndarray:
    """A method's array on the run's shared grid ``t_s``: a method with its own coarser ``t_s`` fills the rows of its
    own times (which are times of the shared grid), NaN between."""
    array = np.asarray(values, dtype=np.float64)
    own = result.get("t_s")
    if own is None:
        return array
    out = np.full(t_s.size, np.nan)
    out[np.searchsorted(t_s, np.asarray(own, dtype=np.float64))] = array
    return out


def _columns(outcome: dict[str, Any]) -> dict[str, np.ndarray]:
    """Every trajectory column by name, on the shared grid: ``t_s``, each method's ``x_m`` and ``v_m_per_s``, then each
    method's ``energy_j`` (and energy terms where asked) and ``error_m`` (x - x_truth, where the truth is known)."""
    t_s = np.asarray(outcome["t_s"], dtype=np.float64)
    results: dict[str, dict[str, Any]] = outcome["results"]
    truth = outcome.get(TRUTH_KEY)
    columns: dict[str, np.ndarray] = {"t_s": t_s}
    for name, result in results.items():
        for field in STATE_FIELDS:
            columns[f"{name}_{field}"] = on_shared_grid(result[field], result, t_s)
    for name, result in results.items():
        for field in BOOKKEEPING_FIELDS:
            if field in result:
                columns[f"{name}_{field}"] = on_shared_grid(result[field], result, t_s)
        if truth is not None:
            columns[f"{name}_error_m"] = columns[f"{name}_x_m"] - np.asarray(truth, dtype=np.float64)
    return columns


def trajectories_csv(outcome: dict[str, Any]) -> str:
    """The run's columns (see :func:`_columns`) as CSV, one row per sample of the shared grid ``t_s``.

    A cell is empty after a divergence, and between the steps of a fixed-step method coarser than the
    grid: such a method has values only in the rows of its own steps (its ``results[m].t_s`` in JSON).
    """
    columns = _columns(outcome)
    rows = np.column_stack(list(columns.values())).tolist()
    lines = [",".join(columns)]
    lines += [",".join(_cell(v) for v in row) for row in rows]
    return "\r\n".join(lines) + "\r\n"


def trajectories_arrow(outcome: dict[str, Any]) -> bytes:
    """The run as one Arrow IPC stream: a record batch of trajectories, the rest as JSON metadata."""
    import pyarrow as pa  # imported on first use: only the answers that ask for Arrow pay for loading it

    columns = {name: pa.array(values, mask=~np.isfinite(values)) for name, values in _columns(outcome).items()}
    arrays = (*ARRAY_FIELDS, "t_s")
    scalars = {name: {key: value for key, value in result.items() if key not in arrays} for name, result in outcome["results"].items()}
    metadata = {
        f"{METADATA_PREFIX}{key}": orjson.dumps(value, option=ORJSON_OPTIONS)
        for key, value in (("parameters", outcome["parameters"]), ("system", outcome["system"]), ("results", scalars))
    }
    metadata[f"{METADATA_PREFIX}warnings"] = orjson.dumps(outcome["warnings"])
    table = pa.table(columns, metadata=metadata)
    sink = pa.BufferOutputStream()
    with pa.ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    return bytes(sink.getvalue().to_pybytes())
