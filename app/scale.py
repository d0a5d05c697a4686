"""``python -m app sweep|uncertainty SPEC.json --output OUT.parquet [--scheduler ADDRESS]``: at any size, on Dask.

SPEC.json is a ``POST /sweep`` body. Its cases are split into chunks of consecutive indices; each chunk is one task,
:func:`sweep_chunk`, which rebuilds the plan from the SPEC on the worker (the installed package, its compiled
kernels cached there) and evaluates its cases. Without ``--scheduler`` the tasks run on a ``LocalCluster`` sized to
the machine (``--n-workers``); ``--in-process`` runs them here, without Dask. A task whose worker dies is retried
on another (``--retries``), and because a case's result depends only on its index, the output is the same on any
cluster and in process, bit for bit on the same CPU type.

The output is Parquet (pyarrow): one row per case, a column per axis field and per metric, in case order; the
SPEC, the fluid and the units are in the file's metadata (``viscospring.spec``, ``viscospring.fluid``,
``viscospring.units``). ``uncertainty`` takes a ``POST /uncertainty`` body: its samples are drawn once, before any
chunking; the Parquet rows are the Monte Carlo samples (inputs and metrics), and the answer's bands, statistics and
Sobol indices (as ``/uncertainty`` gives them) are in the metadata as ``viscospring.uncertainty``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import orjson

from app.model.fluids import FluidTableError, load_fluid_table
from app.simulation.errors import RefusedError
from app.simulation.sweeps import METRICS
from app.web.sweep import SweepRequest, chunks, spec_plan, sweep_chunk, sweep_plan
from app.web.uncertainty import UncertaintyRequest, spec_study, study_answer, uncertainty_chunk

DEFAULT_CHUNK = 100_000  # cases per task: about a tenth of a second of a core for a linear law, a few MB of results
MAX_SPEC_BYTES = 1024 * 1024  # a SPEC is a request body: a megabyte is far more than the largest valid one
DEFAULT_RETRIES = 3  # a task whose worker dies goes to another this many times


def run_in_process(task: Any, spec: str, extra: tuple[Any, ...], cases: int, size: int) -> list[dict[str, np.ndarray]]:
    """The chunks here, one after the other."""
    return [task(spec, *extra, start, stop) for start, stop in chunks(cases, size)]


def run_on_dask(
    task: Any, spec: str, extra: tuple[Any, ...], cases: int, size: int, options: argparse.Namespace
) -> list[dict[str, np.ndarray]]:
    """The chunks as Dask tasks, on the scheduler given or on a LocalCluster of ``--n-workers`` processes."""
    from distributed import Client, LocalCluster
    from distributed.diagnostics.progressbar import progress as progress_bar

    cluster = None
    if options.scheduler is None:
        workers = options.n_workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster if cluster is not None else options.scheduler)
    try:
        futures = [client.submit(task, spec, *extra, a, b, retries=options.retries, pure=False) for a, b in chunks(cases, size)]
        if not options.quiet:
            progress_bar(futures)
        return list(client.gather(futures))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run(task: Any, spec: str, extra: tuple[Any, ...], cases: int, options: argparse.Namespace) -> list[dict[str, np.ndarray]]:
    if options.in_process:
        return run_in_process(task, spec, extra, cases, options.chunk)
    return run_on_dask(task, spec, extra, cases, options.chunk, options)


def write_parquet(path: Path, spec: str, parts: list[dict[str, np.ndarray]], fluid: dict[str, Any]) -> int:
    """One row per case, in case order; returns the rows written."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    plan = spec_plan(spec)
    columns = [a.field for a in plan.axes] + list(plan.metrics)
    data = {name: np.concatenate([part[name] for part in parts]) for name in columns}
    table = pa.table(data)
    metadata = {
        b"viscospring.spec": spec.encode(),
        b"viscospring.fluid": json.dumps(fluid).encode(),
        b"viscospring.units": json.dumps({name: METRICS[name].unit for name in plan.metrics}).encode(),
    }
    pq.write_table(table.replace_schema_metadata(metadata), path)
    rows: int = table.num_rows
    return rows


def _parser(name: str, what: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=f"python -m app {name}", description=f"Run a {what} SPEC of any size, on Dask.")
    parser.add_argument("spec", type=Path, help=f"the {what} request body, as a JSON file")
    parser.add_argument("--output", type=Path, required=True, help="the Parquet file to write")
    parser.add_argument("--scheduler", help="a Dask scheduler's address (tcp://host:8786); default: a LocalCluster")
    parser.add_argument("--n-workers", type=int, default=None, help="the LocalCluster's worker processes (default: one per core)")
    parser.add_argument("--in-process", action="store_true", help="run here, without Dask")
    parser.add_argument("--chunk", type=int, default=DEFAULT_CHUNK, help=f"cases per task (default {DEFAULT_CHUNK})")
    parser.add_argument("--retries", type=int, default=DEFAULT_RETRIES, help="times a task is retried when its worker dies")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def _spec_text(path: Path) -> str:
    if path.stat().st_size > MAX_SPEC_BYTES:
        raise ValueError(f"{path} is over {MAX_SPEC_BYTES} bytes: not a SPEC")
    return path.read_text(encoding="utf-8")


def _refused(name: str, exc: Exception) -> int:
    field = getattr(exc, "field", None)
    print(f"viscospring {name}: {field + ': ' if field else ''}{exc}", file=sys.stderr)
    return 2


def sweep_command(argv: list[str]) -> int:
    """``python -m app sweep``: parse, plan (refusing a bad SPEC with one line), run, write."""
    args = _parser("sweep", "/sweep").parse_args(argv)
    try:
        request = SweepRequest.model_validate_json(_spec_text(args.spec))
        plan, fluid = sweep_plan(request, load_fluid_table())
        spec = request.model_dump_json(by_alias=True)  # the SPEC as validated: the same text on every worker
        if args.chunk < 1:
            raise ValueError("--chunk must be at least 1")
    except (OSError, ValueError, RefusedError, FluidTableError) as exc:
        return _refused("sweep", exc)
    started = time.perf_counter()
    parts = _run(sweep_chunk, spec, (), plan.cases, args)
    rows = write_parquet(args.output, spec, parts, fluid)
    print(f"{rows} cases, {len(plan.metrics)} metrics in {time.perf_counter() - started:.3g} s: {args.output}", file=sys.stderr)
    return 0


def uncertainty_command(argv: list[str]) -> int:
    """``python -m app uncertainty``: the samples drawn here, their metrics on Dask, the bands and indices here."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    args = _parser("uncertainty", "/uncertainty").parse_args(argv)
    try:
        request = UncertaintyRequest.model_validate_json(_spec_text(args.spec))
        spec = request.model_dump_json()
        _, study = spec_study(spec)
        if args.chunk < 1:
            raise ValueError("--chunk must be at least 1")
    except (OSError, ValueError, RefusedError, FluidTableError) as exc:
        return _refused("uncertainty", exc)
    started = time.perf_counter()
    mc = _run(uncertainty_chunk, spec, ("monte_carlo",), study.monte_carlo.shape[0], args)
    sobol = _run(uncertainty_chunk, spec, ("sobol",), study.sobol.shape[0], args)
    values: dict[str, np.ndarray] = {name: np.concatenate([part[name] for part in mc]) for name in request.metrics}
    outputs = np.concatenate([part[request.sensitivity_metric] for part in sobol])
    answer = study_answer(request, study, values, outputs)
    columns = {d.field: study.monte_carlo[:, j] for j, d in enumerate(study.distributions)} | values
    table = pa.table(columns)
    meta = {
        b"viscospring.spec": spec.encode(),
        b"viscospring.uncertainty": orjson.dumps(answer, option=orjson.OPT_SERIALIZE_NUMPY),
    }
    pq.write_table(table.replace_schema_metadata(meta), args.output)
    seconds = time.perf_counter() - started
    print(f"{table.num_rows} samples and {study.sobol.shape[0]} Sobol cases in {seconds:.3g} s: {args.output}", file=sys.stderr)
    return 0
