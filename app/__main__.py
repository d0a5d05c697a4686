"""``python -m app [--host H] [--port P]``: build the service from its settings and serve it with uvicorn."""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path

import uvicorn

from app.model.fluids import FluidTableError
from app.web.settings import Settings, SettingsError

GRACEFUL_SHUTDOWN_S = 10  # on SIGTERM, requests in flight get this long to finish (a simulation takes under a second)
PREBUILT_CACHE_ENV = "VISCOSPRING_PREBUILT_NUMBA_CACHE"  # a read-only directory of compiled kernels (the container's)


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
    """Parse flags over ``VISCOSPRING_*`` environment settings and run the server."""
    try:
        defaults = Settings.load()
        parser = argparse.ArgumentParser(prog="python -m app", description="Serve viscospring.")
        parser.add_argument("--host", default=defaults.host, help=f"address to listen on (env VISCOSPRING_HOST, default {defaults.host})")
        parser.add_argument("--port", type=int, default=defaults.port, help=f"TCP port (env VISCOSPRING_PORT, default {defaults.port})")
        args = parser.parse_args(argv)
        settings = Settings.load(host=args.host, port=args.port)
        prepare_numba_cache()
        from app.main import create_app  # after the settings: a bad setting is reported before anything is imported

        app = create_app(settings)
    except (SettingsError, FluidTableError) as exc:
        print(f"viscospring: {exc}", file=sys.stderr)
        return 2
    uvicorn.run(app, host=settings.host, port=settings.port, server_header=False, timeout_graceful_shutdown=GRACEFUL_SHUTDOWN_S)
    return 0


if __name__ == "__main__":
    sys.exit(main())
