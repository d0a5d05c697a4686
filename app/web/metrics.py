"""Prometheus metrics of one service process: requests, latencies, the queue and why requests were refused.

Each app has its own registry (so that tests may build many apps); ``GET /metrics`` serves it in the
Prometheus text format. With several worker processes each reports its own figures; a scraper sums them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from prometheus_client import CollectorRegistry, Counter, Gauge, Histogram, generate_latest
from prometheus_client.exposition import CONTENT_TYPE_LATEST

LATENCY_BUCKETS_S = (0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0)  # from /healthz to the budget
CONTENT_TYPE = CONTENT_TYPE_LATEST


@dataclass
class Metrics:
    """The service's counters and gauges, in a registry of their own."""

    registry: CollectorRegistry = field(default_factory=lambda: CollectorRegistry(auto_describe=True))

    def __post_init__(self) -> None:
        r = self.registry
        self.requests = Counter("viscospring_requests_total", "Requests answered, by route and status.", ["route", "status"], registry=r)
        self.latency = Histogram(
            "viscospring_request_seconds",
            "Time from request to last byte sent, by route.",
            ["route"],
            buckets=LATENCY_BUCKETS_S,
            registry=r,
        )
        self.refusals = Counter("viscospring_refusals_total", "Requests refused, by reason.", ["reason"], registry=r)
        self.rate_limited = Counter("viscospring_rate_limited_total", "Requests answered 429 by the per-client request limit.", registry=r)
        self.queue_depth = Gauge("viscospring_queue_waiting", "Computing requests waiting for a worker.", registry=r)
        self.queue_cpu = Gauge("viscospring_queue_waiting_cpu_seconds", "Estimated CPU seconds of the waiting requests.", registry=r)
        self.running = Gauge("viscospring_running", "Computing requests running now.", registry=r)
        self.estimated = Counter("viscospring_estimated_cpu_seconds_total", "Estimated CPU seconds of the requests admitted.", registry=r)
        self.ready = Gauge("viscospring_ready", "1 once warm-up is done and until shutdown begins.", registry=r)

    def exposition(self) -> bytes:
        """The registry in the Prometheus text format."""
        return generate_latest(self.registry)
