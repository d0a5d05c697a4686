"""``python -m app [--host H] [--port P] [--workers N]``: build the service from its settings and serve it with uvicorn.

``python -m app sweep|uncertainty SPEC.json --output OUT.parquet [--scheduler ADDRESS]`` runs a study instead (:mod:`app.scale`).

One process by default; ``--workers N`` runs N (each with its own compute queue, CPU quotas and
request buckets: see docs/serving.md). uvicorn's own ``X-Forwarded-For`` handling is off: the app
believes that header only from ``VISCOSPRING_TRUSTED_PROXIES``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path
from typing import Any

import uvicorn

from app.model.fluids import FluidTableError
from app.web.settings import ENV_PREFIX, Settings, SettingsError

GRACEFUL_SHUTDOWN_S = 10  # on SIGTERM, requests in flight get this long to finish (one costs at most the CPU budget)
PREBUILT_CACHE_ENV = "VISCOSPRING_PREBUILT_NUMBA_CACHE"  # a read-only directory of compiled kernels (the container's)
MAX_CONNECTIONS = 512  # connections and tasks one process holds before uvicorn answers 503: well inside 1,024 file descriptors
KEEP_ALIVE_S = 5  # an idle keep-alive connection is closed after this
LOG_FORMAT = "%(asctime)s %(levelname)s %(name)s [%(request_id)s] %(message)s"
LOG_CONFIG: dict[str, Any] = {
    "version": 1,
    "disable_existing_loggers": False,
    "filters": {"request_id": {"()": "app.web.middleware.RequestIdFilter"}},
    "formatters": {"plain": {"format": LOG_FORMAT}},
    "handlers": {
        "stderr": {"class": "logging.StreamHandler", "formatter": "plain", "filters": ["request_id"], "stream": "ext://sys.stderr"}
    },
    "loggers": {
        "viscospring": {"handlers": ["stderr"], "level": "INFO", "propagate": False},
        "uvicorn": {"handlers": ["stderr"], "level": "INFO", "propagate": False},
        "uvicorn.error": {"level": "INFO"},
    },
}


def prepare_numba_cache() -> None:
    """Copy a read-only pre-built kernel cache to the writable ``NUMBA_CACHE_DIR`` (numba needs to write there).

    This is how a container with a read-only root file system starts without compiling. The copy is made
    beside the target and renamed into place, so a start killed halfway never leaves half a cache.
    """
    source, target = os.environ.get(PREBUILT_CACHE_ENV), os.environ.get("NUMBA_CACHE_DIR")
    if not (source and target and Path(source).is_dir()) or Path(target).exists():
        return
    partial = Path(f"{target}.partial-{os.getpid()}")
    shutil.copytree(source, partial)
    try:
        partial.rename(target)
    except OSError:  # another worker process put its copy there first
        shutil.rmtree(partial, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    """Parse flags over ``VISCOSPRING_*`` environment settings and run the server (``sweep ...``: a sweep on Dask)."""
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] in (["sweep"], ["uncertainty"]):
        from app.scale import sweep_command, uncertainty_command

        return (sweep_command if argv[0] == "sweep" else uncertainty_command)(argv[1:])
    try:
        defaults = Settings.load()
        parser = argparse.ArgumentParser(prog="python -m app", description="Serve viscospring.")
        parser.add_argument("--host", default=defaults.host, help=f"address to listen on (env VISCOSPRING_HOST, default {defaults.host})")
        parser.add_argument("--port", type=int, default=defaults.port, help=f"TCP port (env VISCOSPRING_PORT, default {defaults.port})")
        parser.add_argument(
            "--workers",
            type=int,
            default=defaults.workers,
            help=f"web worker processes (env VISCOSPRING_WORKERS, default {defaults.workers})",
        )
        args = parser.parse_args(argv)
        settings = Settings.load(host=args.host, port=args.port, workers=args.workers)
        prepare_numba_cache()
        from app.main import create_app  # after the settings: a bad setting is reported before anything is imported

        app = create_app(settings)  # in every case: a bad fluid table stops the start here, with one line
    except (SettingsError, FluidTableError) as exc:
        print(f"viscospring: {exc}", file=sys.stderr)
        return 2
    options: dict[str, Any] = {
        "host": settings.host,
        "port": settings.port,
        "server_header": False,
        "proxy_headers": False,
        "access_log": False,
        "log_config": LOG_CONFIG,
        "limit_concurrency": MAX_CONNECTIONS,
        "timeout_keep_alive": KEEP_ALIVE_S,
        "timeout_graceful_shutdown": GRACEFUL_SHUTDOWN_S,
    }
    if settings.workers == 1:
        uvicorn.run(app, **options)
        return 0
    # Worker processes build their own app from the environment: hand them the settings the flags gave.
    os.environ.update({f"{ENV_PREFIX}HOST": settings.host, f"{ENV_PREFIX}PORT": str(settings.port), f"{ENV_PREFIX}WORKERS": "1"})
    uvicorn.run("app.main:create_app", factory=True, workers=settings.workers, **options)
    return 0


if __name__ == "__main__":
    sys.exit(main())
