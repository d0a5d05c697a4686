"""Response encoders: orjson for JSON (NumPy arrays natively), and CSV of trajectories."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import orjson
from fastapi.responses import Response

ORJSON_OPTIONS = orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS
CSV_MEDIA_TYPE = "text/csv"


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
