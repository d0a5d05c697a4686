"""A gate in front of the simulations: a few compute at once, a bounded queue waits, the rest get 503 at once."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import anyio
import anyio.to_thread

T = TypeVar("T")
RETRY_AFTER_S = 1  # a simulation takes milliseconds: a client may try again a second later


class ServiceBusyError(RuntimeError):
    """Every running and waiting place is taken."""

    def __init__(self, capacity: int) -> None:
        super().__init__(f"the service is running and queueing {capacity} simulations; try again in {RETRY_AFTER_S} s")
        self.retry_after_s = RETRY_AFTER_S


class SimulationGate:
    """Run blocking work in worker threads, ``max_running`` at a time with ``max_waiting`` queued behind.

    The compiled kernels release the GIL, so the running ones use separate cores; the event loop
    stays free, so ``/healthz`` and ``/fluids`` answer while simulations run.
    """

    def __init__(self, max_running: int, max_waiting: int) -> None:
        self._limiter = anyio.CapacityLimiter(max_running)
        self.capacity = max_running + max_waiting
        self.in_flight = 0

    async def run(self, fn: Callable[..., T], *args: object) -> T:
        """Run ``fn(*args)`` in a worker thread once a place is free; raise :class:`ServiceBusyError` if none will be."""
        if self.in_flight >= self.capacity:
            raise ServiceBusyError(self.capacity)
        self.in_flight += 1
        try:
            return await anyio.to_thread.run_sync(fn, *args, limiter=self._limiter)
        finally:
            self.in_flight -= 1
