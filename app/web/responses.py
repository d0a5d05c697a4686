"""Response encoders: orjson for JSON (NumPy arrays natively), CSV of trajectories, and an Arrow IPC stream.

The Arrow stream carries the trajectories as float64 columns (``t_s``, then ``<method>_<array>``, nulls
after a divergence) and everything else of the JSON answer (parameters, system, per-method results
without their arrays, warnings) as JSON in the schema's metadata: the same answer, about a tenth of the
encoding time for 10,001 points.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import orjson
from fastapi.responses import Response

ORJSON_OPTIONS = orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS
CSV_MEDIA_TYPE = "text/csv"
ARROW_MEDIA_TYPE = "application/vnd.apache.arrow.stream"
ARRAY_FIELDS = ("x_m", "v_m_per_s", "energy_j", "kinetic_energy_j", "potential_energy_j", "dissipated_energy_j")
METADATA_PREFIX = "viscospring."  # the schema metadata keys: viscospring.parameters, .system, .results, .warnings


class FastJSONResponse(Response):
    """JSON encoded by orjson, which writes NumPy arrays directly and never emits NaN or Infinity."""

    media_type = "application/json"

    def render(self, content: Any) -> bytes:
        """Encode ``content``; non-finite floats become null, so the body is always valid JSON."""
        return orjson.dumps(content, option=ORJSON_OPTIONS)


def _cell(value: float) -> str:
    return repr(value) if math.isfinite(value) else ""


def trajectories_csv(t_s: np.ndarray, results: dict[str, dict[str, Any]]) -> str:
    """``t_s`` then ``<method>_x_m``, ``<method>_v_m_per_s`` columns; empty cells after a divergence."""
    header = ["t_s"]
    columns = [t_s]
    for name, result in results.items():
        header += [f"{name}_x_m", f"{name}_v_m_per_s"]
        columns += [np.asarray(result["x_m"], dtype=np.float64), np.asarray(result["v_m_per_s"], dtype=np.float64)]
    rows = np.column_stack(columns).tolist()
    lines = [",".join(header)]
    lines += [",".join(_cell(v) for v in row) for row in rows]
    return "\r\n".join(lines) + "\r\n"


def trajectories_arrow(outcome: dict[str, Any]) -> bytes:
    """The run as one Arrow IPC stream: a record batch of trajectories, the rest as JSON metadata."""
    import pyarrow as pa  # imported on first use: only the answers that ask for Arrow pay for loading it

    columns: dict[str, Any] = {"t_s": pa.array(np.asarray(outcome["t_s"], dtype=np.float64))}
    scalars: dict[str, dict[str, Any]] = {}
    for name, result in outcome["results"].items():
        scalars[name] = {key: value for key, value in result.items() if key not in ARRAY_FIELDS}
        for field in ARRAY_FIELDS:
            if field in result:
                values = np.asarray(result[field], dtype=np.float64)
                columns[f"{name}_{field}"] = pa.array(values, mask=~np.isfinite(values))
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
