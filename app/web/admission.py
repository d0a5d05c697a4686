"""Admission by cost: who may compute, how much may wait, and how much of the machine one client may take.

Every computing request arrives with its estimated CPU cost (:mod:`app.simulation.cost`). It is

1. charged to its client's CPU quota, a token bucket of CPU seconds (refused with 429 when empty), so
   one client cannot take more than :attr:`Admission.client_share` of the machine;
2. queued if the work already waiting is under ``max_waiting_cpu_s`` (refused with 503 otherwise:
   the queue is bounded by how long it takes to drain, not by how many requests it holds);
3. run in a worker thread, at most ``workers`` at once, with a cancel flag that is set when the client
   goes away, so that abandoned work stops. When every worker is busy, a cheap job (the page's runs cost
   milliseconds) waits in an express lane of its own, with its own thread and its own bound, instead of
   behind a dear one; a queue full of dear work still lets cheap work through.

A guard in front of the framework refuses a request with 503 before its body is read while both lanes
are full, which costs microseconds, not the parse and validation of a request that would be refused
anyway. On shutdown the queue is closed: waiting requests and new ones get 503, running ones finish.
"""

from __future__ import annotations

import asyncio
import ipaddress
import math
import random
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeVar

import anyio
import anyio.to_thread
import numpy as np
import orjson
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from app import solver

T = TypeVar("T")
IPV6_CLIENT_PREFIX = 64  # one IPv6 subscriber gets a /64; keying by full address would give each a fresh bucket per address
MAX_TRACKED_CLIENTS = 10_000  # quota buckets kept; the least recently seen client is forgotten first
RETRY_JITTER_S = 1.0  # Retry-After is spread over this many extra seconds ...
RETRY_JITTER_FRACTION = 0.5  # ... and half the wait again, so that refused clients do not all return together
EXPRESS_MAX_COST_S = 0.05  # a job estimated under this (the page's runs cost milliseconds) may take the express lane
# A job estimated under this runs in the event loop when a worker is free: handing it to a thread costs about
# 0.4 ms of a 1-2 ms run whose Python parts hold the GIL anyway, and 5 ms is the longest other requests' I/O waits.
INLINE_MAX_COST_S = 0.005
EXPRESS_WORKERS = 1  # one more thread for cheap jobs when every worker is busy: they never queue behind a dear job
EXPRESS_MAX_WAITING_CPU_S = 0.5  # cheap work waiting for it: a hundred of the page's runs, drained in half a second
WATCH_INTERVAL_S = 0.05  # how often a non-conforming server's receive() is asked again
MIN_WAIT_S = 1e-3  # a bucket at exactly zero waits this long for its first token
MIN_RETRY_AFTER_S = 1  # the smallest Retry-After worth sending


class ServiceBusyError(RuntimeError):
    """The queue is full or closing; ``retry_after_s`` says when to come back."""

    def __init__(self, detail: str, retry_after_s: int) -> None:
        super().__init__(detail)
        self.detail = detail
        self.retry_after_s = retry_after_s


class QuotaExceededError(RuntimeError):
    """A client has used its share of the machine; ``retry_after_s`` says when it will have enough again."""

    def __init__(self, detail: str, retry_after_s: int) -> None:
        super().__init__(detail)
        self.detail = detail
        self.retry_after_s = retry_after_s


def client_key(scope: Scope) -> str:
    """Whom a request counts against: its address, or for IPv6 its /64 network."""
    host = (scope.get("client") or ("unknown", 0))[0]
    try:
        address = ipaddress.ip_address(host)
    except ValueError:
        return str(host)
    if address.version == 6 and not address.ipv4_mapped:
        return str(ipaddress.ip_network(f"{address}/{IPV6_CLIENT_PREFIX}", strict=False))
    return str(address.ipv4_mapped or address) if address.version == 6 else str(address)


@dataclass
class TokenBuckets:
    """One token bucket per key: ``rate`` tokens a second up to ``burst``; ``take`` says how long until there are enough."""

    rate: float
    burst: float
    buckets: OrderedDict[str, tuple[float, float]] = field(default_factory=OrderedDict)

    def take(self, key: str, amount: float, now: float) -> float:
        """Spend ``amount`` tokens of ``key``; 0 if any were left, else the seconds until some will be (nothing spent).

        A bucket may go into debt: a request dearer than the whole burst still runs when the bucket has tokens,
        and its client then waits the debt off, so the average stays at ``rate`` whatever the requests cost.
        """
        tokens, last = self.buckets.pop(key, (self.burst, now))
        tokens = min(self.burst, tokens + (now - last) * self.rate)
        wait = 0.0
        if tokens > 0.0:
            tokens -= amount
        else:
            wait = -tokens / self.rate + MIN_WAIT_S
        self.buckets[key] = (tokens, now)
        if len(self.buckets) > MAX_TRACKED_CLIENTS:
            self.buckets.popitem(last=False)
        return wait


def _retry_after(seconds: float) -> int:
    jitter = random.uniform(0.0, RETRY_JITTER_S + RETRY_JITTER_FRACTION * seconds)
    return max(MIN_RETRY_AFTER_S, math.ceil(seconds + jitter))


@dataclass
class Lane:
    """Workers and the work waiting for them: at most ``max_waiting_cpu_s`` of estimated CPU seconds queued."""

    limiter: anyio.CapacityLimiter
    max_waiting_cpu_s: float
    waiting: int = 0
    waiting_cpu_s: float = 0.0

    def full(self) -> bool:
        """Whether the lane refuses whatever comes (an empty lane always takes one job, however dear)."""
        return self.waiting > 0 and self.waiting_cpu_s >= self.max_waiting_cpu_s

    def takes(self, cost_s: float) -> bool:
        """Whether a job of ``cost_s`` may wait here."""
        return not self.waiting or self.waiting_cpu_s + cost_s <= self.max_waiting_cpu_s


class Admission:
    """The service's compute queue: ``workers`` running, at most ``max_waiting_cpu_s`` of estimated work waiting.

    Cheap jobs (under :data:`EXPRESS_MAX_COST_S`) have a lane of their own, so that a queue full of dear
    work still lets them through.
    """

    def __init__(self, workers: int, max_waiting_cpu_s: float, client_share: float, client_burst_s: float) -> None:
        self.workers = workers
        self.client_share = client_share
        self.quotas = TokenBuckets(rate=client_share * workers, burst=client_share * workers * client_burst_s)
        self.main = Lane(anyio.CapacityLimiter(workers), max_waiting_cpu_s)
        self.express = Lane(anyio.CapacityLimiter(EXPRESS_WORKERS), EXPRESS_MAX_WAITING_CPU_S)
        self.running = 0
        self.closing = False
        self._waiters: set[anyio.CancelScope] = set()

    @property
    def waiting(self) -> int:
        """Jobs waiting in both lanes."""
        return self.main.waiting + self.express.waiting

    @property
    def waiting_cpu_s(self) -> float:
        """Estimated CPU seconds waiting in both lanes."""
        return self.main.waiting_cpu_s + self.express.waiting_cpu_s

    # --- the cheap check, before the body is read --------------------------------------------
    def full(self) -> bool:
        """Whether new work would be refused whatever its cost: both lanes hold their limit, or the queue is closing.

        While only the main lane is full a request is still parsed and priced (a cheap one gets through);
        the per-address request limit bounds what that parsing costs.
        """
        return self.closing or (self.main.full() and self.express.full())

    def busy_error(self) -> ServiceBusyError:
        """The refusal of a request that cannot be queued, with a Retry-After from the time the queue takes to drain."""
        if self.closing:
            return ServiceBusyError("the service is shutting down; try again shortly", _retry_after(MIN_RETRY_AFTER_S))
        drain = self.main.waiting_cpu_s / self.workers
        detail = f"the service has {self.waiting} requests ({self.waiting_cpu_s:.2g} s of work) waiting; try again in a moment"
        return ServiceBusyError(detail, _retry_after(drain))

    # --- admission and the run ----------------------------------------------------------------
    def charge(self, client: str, cost_s: float) -> None:
        """Take ``cost_s`` from the client's CPU quota, or refuse with :class:`QuotaExceededError`."""
        wait = self.quotas.take(client, cost_s, anyio.current_time())
        if wait > 0.0:
            share = f"{100 * self.client_share:g} %"
            raise QuotaExceededError(
                f"this client has used its share ({share}) of the service's computing time; try again in {math.ceil(wait)} s",
                _retry_after(wait),
            )

    def _lane(self, cost_s: float) -> Lane:
        """Where a job of ``cost_s`` waits when every worker is busy: a cheap one in the express lane if it has room."""
        if cost_s <= EXPRESS_MAX_COST_S and self.express.takes(cost_s):
            return self.express
        return self.main

    async def run(self, fn: Callable[[np.ndarray], T], cost_s: float, client: str, receive: Receive | None = None) -> T:
        """Run ``fn(cancel_flag)`` in a worker thread once admitted; the flag is set if the client disconnects."""
        lane = self._lane(cost_s)
        if self.closing or not lane.takes(cost_s):
            raise self.busy_error()
        self.charge(client, cost_s)
        cancel = solver.cancel_flag()
        watcher = asyncio.ensure_future(_watch_disconnect(receive, cancel)) if receive is not None else None
        try:
            return await self._queued(fn, cost_s, lane, cancel)
        finally:
            if watcher is not None:
                watcher.cancel()

    async def _queued(self, fn: Callable[[np.ndarray], T], cost_s: float, lane: Lane, cancel: np.ndarray) -> T:
        limiter = self.main.limiter
        try:
            limiter.acquire_nowait()  # a free worker: no wait, nothing queued
        except anyio.WouldBlock:
            limiter = lane.limiter
            await self._wait_for_worker(lane, cost_s)
        self.running += 1
        try:
            if cancel[0]:
                raise solver.RunCancelledError("the client went away while waiting")
            if limiter is self.main.limiter and cost_s <= INLINE_MAX_COST_S:
                return fn(cancel)
            return await anyio.to_thread.run_sync(fn, cancel, abandon_on_cancel=False)
        finally:
            self.running -= 1
            limiter.release()

    async def _wait_for_worker(self, lane: Lane, cost_s: float) -> None:
        lane.waiting += 1
        lane.waiting_cpu_s += cost_s
        scope = anyio.CancelScope()
        self._waiters.add(scope)
        try:
            with scope:
                await lane.limiter.acquire()
        finally:
            self._waiters.discard(scope)
            lane.waiting -= 1
            lane.waiting_cpu_s = max(lane.waiting_cpu_s - cost_s, 0.0)
        if scope.cancelled_caught:  # closed while waiting
            raise self.busy_error()

    def close(self) -> None:
        """Stop admitting: waiting requests and new ones are refused with 503; running ones finish."""
        self.closing = True
        for scope in list(self._waiters):
            scope.cancel()


async def _watch_disconnect(receive: Receive, cancel: np.ndarray) -> None:
    """Set ``cancel`` when the client disconnects (the ASGI server sends ``http.disconnect``).

    After the body, a conforming server's ``receive`` waits until the disconnect; one that answers at once
    with anything else is polled at :data:`WATCH_INTERVAL_S`, never in a busy loop.
    """
    while True:
        message = await receive()
        if message["type"] == "http.disconnect":
            cancel[0] = 1
            return
        await asyncio.sleep(WATCH_INTERVAL_S)


class AdmissionGuard:
    """Refuse computing requests with 503 before their body is read while the queue is full or closing."""

    def __init__(self, app: ASGIApp, admission: Admission, paths: frozenset[str]) -> None:
        self.app = app
        self.admission = admission
        self.paths = paths

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and scope["path"] in self.paths and self.admission.full():
            error = self.admission.busy_error()
            await send_json(send, 503, {"detail": error.detail}, [(b"retry-after", str(error.retry_after_s).encode())])
            return
        await self.app(scope, receive, send)


async def send_json(send: Send, status: int, body: dict[str, Any], extra: list[tuple[bytes, bytes]] | None = None) -> None:
    """Send a small JSON response straight through ASGI."""
    payload = orjson.dumps(body)
    headers = [(b"content-type", b"application/json"), (b"content-length", str(len(payload)).encode()), *(extra or [])]
    start: Message = {"type": "http.response.start", "status": status, "headers": headers}
    await send(start)
    await send({"type": "http.response.body", "body": payload})
