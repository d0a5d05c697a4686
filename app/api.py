"""HTTP routes: the page, the simulation, the studies, the fluid table, the catalogue and liveness. No physics here.

Each handler takes its request model as a parameter (FastAPI validates it) and the service's
state (fluid table, computing) through dependencies. A computing request is priced in
:mod:`app.web.runs` (refused with 422 if over the budget) and then queued by cost
(:mod:`app.web.admission`) to run in a worker thread.
"""

from __future__ import annotations

from pathlib import Path as FilePath
from typing import Annotated, Any

import orjson
from fastapi import APIRouter, Depends, Header, Path, Query, Request
from fastapi.responses import HTMLResponse, PlainTextResponse, Response
from fastapi.templating import Jinja2Templates

from app import __version__
from app.model.fluids import Fluid, PropertyCurve
from app.simulation.methods import method_names
from app.web import bounds, i18n
from app.web.catalogue import CatalogueBody, CatalogueCache
from app.web.errors import BusyBody, ErrorBody
from app.web.measure import FallingBallRequest, FallingBallResponse, FitRequest, FitResponse, falling_ball_job, fit_job
from app.web.metrics import CONTENT_TYPE as METRICS_CONTENT_TYPE
from app.web.responses import ARROW_MEDIA_TYPE, CSV_MEDIA_TYPE, FastJSONResponse
from app.web.routing import JsonRoute
from app.web.runs import (
    Compute,
    FluidTable,
    compare_fluids_job,
    convergence_job,
    critical_damping_response,
    fluid_at,
    fluid_curve,
    simulation_job,
    simulation_outcome,
    without_truth,
)
from app.web.schemas import (
    SIMULATION_EXAMPLE,
    CompareFluidsRequest,
    CompareFluidsResponse,
    ConvergenceRequest,
    ConvergenceResponse,
    CriticalDampingPreset,
    CriticalDampingRequest,
    FluidNotFound,
    Health,
    Readiness,
    SimulationQuery,
    SimulationRequest,
    SimulationResponse,
)
from app.web.sweep import SweepRequest, SweepResponse, sweep_job
from app.web.uncertainty import UncertaintyRequest, UncertaintyResponse, uncertainty_job

TEMPLATES = Jinja2Templates(directory=FilePath(__file__).with_name("templates"))
EXAMPLE_POINTS = 4  # the documented example run is kept short

_RATE_LIMITED: dict[int | str, dict[str, Any]] = {
    429: {
        "model": BusyBody,
        "description": "Over the per-client rate limit; try again after `Retry-After` seconds.",
        "headers": {"Retry-After": {"description": "Seconds to wait", "schema": {"type": "integer"}}},
    },
}
_TOO_LARGE: dict[int | str, dict[str, Any]] = {413: {"model": BusyBody, "description": "The request body is over 64 KiB."}}
_REFUSED: dict[int | str, dict[str, Any]] = {
    422: {"model": ErrorBody, "description": "A field out of range, an unknown fluid or method, or a run over the work limits."},
    503: {
        "model": BusyBody,
        "description": "Every simulation place is taken; try again after `Retry-After` seconds.",
        "headers": {"Retry-After": {"description": "Seconds to wait", "schema": {"type": "integer"}}},
    },
}
_SIMULATE_RESPONSES: dict[int | str, dict[str, Any]] = {
    200: {
        "description": "Trajectories of every method on one grid, final states, derived quantities and warnings.",
        "content": {
            CSV_MEDIA_TYPE: {"schema": {"type": "string"}, "example": "t_s,rk4_x_m,rk4_v_m_per_s\r\n0.0,0.1,0.0\r\n"},
            ARROW_MEDIA_TYPE: {"schema": {"type": "string", "format": "binary"}},
        },
    },
    **_REFUSED,
    **_RATE_LIMITED,
}
_STUDY_RESPONSES = _REFUSED | _RATE_LIMITED | _TOO_LARGE

router = APIRouter(route_class=JsonRoute)


async def fluid_table(request: Request) -> FluidTable:
    """The service's fluid table, loaded when the app was built."""
    fluids: FluidTable = request.app.state.fluids
    return fluids


def app_catalogue(request: Request) -> CatalogueCache:
    """The catalogue of this app, built once (the registries do not change while it serves)."""
    cached: CatalogueCache | None = getattr(request.app.state, "catalogue", None)
    if cached is None:
        cached = request.app.state.catalogue = CatalogueCache.of(request.app.state.fluids)
    return cached


async def computing(request: Request) -> Compute:
    """The service's limits and admission queue."""
    compute: Compute = request.app.state.compute
    return compute


Fluids = Annotated[FluidTable, Depends(fluid_table)]
Computing = Annotated[Compute, Depends(computing)]
Accept = Annotated[
    str, Header(description="`text/csv` asks for CSV and `application/vnd.apache.arrow.stream` for Arrow, as `format` does.")
]


@router.get("/simulate", response_model=SimulationResponse, responses=_SIMULATE_RESPONSES, tags=["simulation"])
async def simulate_get(
    query: Annotated[SimulationQuery, Query()], request: Request, fluids: Fluids, compute: Computing, accept: Accept = ""
) -> Response:
    """Simulate the sphere on its spring, parameters as query fields (e.g. `?fluid=glycerin&methods=rk4,exact`)."""
    key = compute.simulation_key(query, accept)
    return await compute.answer(request, key, lambda: simulation_job(query, fluids, "query", accept, compute.limits))


@router.post("/simulate", response_model=SimulationResponse, responses=_SIMULATE_RESPONSES | _TOO_LARGE, tags=["simulation"])
async def simulate_post(body: SimulationRequest, request: Request, fluids: Fluids, compute: Computing, accept: Accept = "") -> Response:
    """Simulate the sphere on its spring, parameters as a JSON body (the same fields as the GET query)."""
    key = compute.simulation_key(body, accept)
    return await compute.answer(request, key, lambda: simulation_job(body, fluids, "body", accept, compute.limits))


@router.post("/convergence", response_model=ConvergenceResponse, responses=_STUDY_RESPONSES, tags=["studies"])
async def convergence_study(body: ConvergenceRequest, request: Request, fluids: Fluids, compute: Computing) -> Response:
    """Work-precision study: error against work over a ladder of steps (fixed-step) and tolerances (adaptive), with fitted orders."""
    return await compute.submit(request, convergence_job(body, fluids, compute.limits))


@router.post("/compare-fluids", response_model=CompareFluidsResponse, responses=_STUDY_RESPONSES, tags=["studies"])
async def compare_fluids_study(body: CompareFluidsRequest, request: Request, fluids: Fluids, compute: Computing) -> Response:
    """The same sphere and spring in many fluids (default all), computed together in one batch."""
    return await compute.submit(request, compare_fluids_job(body, fluids, compute.limits))


@router.post("/critical-damping", response_model=CriticalDampingPreset, responses=_REFUSED | _RATE_LIMITED | _TOO_LARGE, tags=["studies"])
async def critical_damping(body: CriticalDampingRequest, fluids: Fluids) -> Response:
    """The viscosity that critically damps this sphere under Stokes drag (zeta = 1), in a custom fluid of the same density."""
    return critical_damping_response(body, fluids)


_FIT_TOO_LARGE: dict[int | str, dict[str, Any]] = {413: {"model": BusyBody, "description": "The request body is over 8 MiB."}}


@router.post("/fit", response_model=FitResponse, responses=_REFUSED | _RATE_LIMITED | _FIT_TOO_LARGE, tags=["measure"])
async def fit_record(body: FitRequest, request: Request, fluids: Fluids, compute: Computing) -> Response:
    """Fit the sphere's model to a measured record (arrays, or a Tracker or CSV file's text): the unknowns with standard
    errors and correlations, the statistics, the teacher's estimate from the logarithmic decrement and the table fluids
    the viscosity matches."""
    return await compute.submit(request, fit_job(body, fluids, compute.limits))


@router.post("/sweep", response_model=SweepResponse, responses=_STUDY_RESPONSES, tags=["sweeps"])
async def sweep(body: SweepRequest, request: Request, fluids: Fluids, compute: Computing) -> Response:
    """A sphere varied along one to three axes (any numeric field, the fluid's temperature or mixture fraction):
    every case's damping ratio, regime, frequency, period, final position, settling time, overshoot and peak Re."""
    return await compute.submit(request, sweep_job(body, fluids, compute.limits, compute.cluster))


@router.post("/uncertainty", response_model=UncertaintyResponse, responses=_STUDY_RESPONSES, tags=["sweeps"])
async def uncertainty(body: UncertaintyRequest, request: Request, fluids: Fluids, compute: Computing) -> Response:
    """The sphere with uncertain inputs: Monte Carlo percentile bands of x(t), each metric's statistics, and the Sobol
    indices (first-order and total, with confidence intervals) of one metric."""
    return await compute.submit(request, uncertainty_job(body, fluids, compute.limits, compute.cluster))


@router.post("/falling-ball", response_model=FallingBallResponse, responses=_STUDY_RESPONSES, tags=["measure"])
async def falling_ball(body: FallingBallRequest, request: Request, fluids: Fluids, compute: Computing) -> Response:
    """A falling-ball viscometer's reading: the viscosity from the ball's terminal speed (wall, end and inertia corrections),
    its uncertainty budget, the Reynolds number, and the simulated fall to check it against."""
    return await compute.submit(request, falling_ball_job(body, fluids))


@router.get("/fluids", response_model=list[Fluid], responses=_RATE_LIMITED, tags=["fluids"])
async def list_fluids(fluids: Fluids) -> Response:
    """Every fluid in the table, with viscosity, density, temperature and source, its property model and that model's range."""
    return FastJSONResponse([fluid.at().model_dump() for fluid in fluids.values()])


_NOT_FOUND: dict[int | str, dict[str, Any]] = {404: {"model": FluidNotFound}}


@router.get("/fluids/{fluid_id}", response_model=Fluid, responses=_NOT_FOUND | _RATE_LIMITED, tags=["fluids"])
async def get_fluid(
    fluid_id: Annotated[str, Path(examples=["glycerin"], description="A fluid id from `/fluids`.")],
    fluids: Fluids,
    temperature_c: Annotated[
        float | None,
        Query(
            ge=-273.15,
            le=bounds.TEMPERATURE_MAX_C,
            description="The fluid at this temperature [deg C], from its property model; absent, the table's own.",
        ),
    ] = None,
    mass_fraction: Annotated[
        float | None,
        Query(ge=0.0, le=1.0, description="A mixture at this solute mass fraction [kg/kg]; absent, the table's own."),
    ] = None,
) -> Response:
    """One fluid by id, at a temperature if asked; an unknown id answers 404 with the valid ids, a temperature
    outside the fluid's model 422 with its range."""
    fluid = fluids.get(fluid_id)
    if fluid is None:
        return FastJSONResponse(
            {"detail": "unknown fluid id; the valid ids are listed at GET /fluids", "valid_ids": list(fluids)}, status_code=404
        )
    return FastJSONResponse(fluid_at(fluid, temperature_c, mass_fraction).model_dump())


@router.get("/fluids/{fluid_id}/curve", response_model=PropertyCurve, responses=_NOT_FOUND | _RATE_LIMITED, tags=["fluids"])
async def get_fluid_curve(
    fluid_id: Annotated[str, Path(examples=["glycerol_water"], description="A fluid id from `/fluids`.")],
    fluids: Fluids,
    mass_fraction: Annotated[
        float | None,
        Query(ge=0.0, le=1.0, description="A mixture at this solute mass fraction [kg/kg]; absent, the table's own."),
    ] = None,
    points: Annotated[
        int, Query(ge=2, le=bounds.CURVE_POINTS_MAX, description="Temperatures sampled evenly over the model's range.")
    ] = bounds.DEFAULT_CURVE_POINTS,
) -> Response:
    """Viscosity and density against temperature over the fluid's model range, for a chart (a fixed point: one sample)."""
    fluid = fluids.get(fluid_id)
    if fluid is None:
        return FastJSONResponse(
            {"detail": "unknown fluid id; the valid ids are listed at GET /fluids", "valid_ids": list(fluids)}, status_code=404
        )
    return FastJSONResponse(fluid_curve(fluid, mass_fraction, points).model_dump())


@router.get("/catalogue", response_model=CatalogueBody, responses=_RATE_LIMITED, tags=["service"])
async def get_catalogue(
    request: Request,
    lang: Annotated[str | None, Query(description="`de`: the human labels and descriptions in German; default English.")] = None,
) -> Response:
    """Drag laws, methods, regimes, presets and every request field's label, unit and bounds: what a client builds its form from."""
    cached = app_catalogue(request)
    if lang is None or lang not in i18n.LANGUAGES or lang == i18n.DEFAULT_LANGUAGE:
        return Response(cached.encoded, media_type="application/json")
    return Response(cached.in_language(lang)[1], media_type="application/json")


@router.get("/healthz", response_model=Health, tags=["service"])
@router.head("/healthz", include_in_schema=False)
async def health(fluids: Fluids) -> Response:
    """Liveness: the service answers and its fluid table is loaded."""
    return FastJSONResponse({"status": "ok", "version": __version__, "fluids": len(fluids), "methods": list(method_names())})


@router.get("/readyz", response_model=Readiness, responses={503: {"model": Readiness}}, tags=["service"])
@router.head("/readyz", include_in_schema=False)
async def ready(request: Request) -> Response:
    """Readiness: 200 once every kernel is compiled and every route warmed, 503 before that and once shutdown begins."""
    is_ready = bool(request.app.state.ready)
    return FastJSONResponse({"ready": is_ready, "version": __version__}, status_code=200 if is_ready else 503)


_METRICS_EXAMPLE = "# HELP viscospring_running Computing requests running now.\n# TYPE viscospring_running gauge\nviscospring_running 0.0\n"


@router.get(
    "/metrics",
    response_class=PlainTextResponse,
    responses={200: {"content": {"text/plain": {"example": _METRICS_EXAMPLE}}}},
    tags=["service"],
)
async def metrics(request: Request) -> Response:
    """Prometheus metrics of this process: requests and latencies by route, the queue, refusals by reason."""
    return Response(request.app.state.metrics.exposition(), media_type=METRICS_CONTENT_TYPE)


@router.get("/", response_class=HTMLResponse, include_in_schema=False)
def page(request: Request) -> Response:
    """The interactive page in its language (``?lang=``, else Accept-Language, else English), its form built from the
    catalogue in that language (also embedded in it as JSON, with the page's messages)."""
    language = i18n.negotiate(request.query_params.get("lang"), request.headers.get("accept-language"))
    data, encoded = app_catalogue(request).in_language(language)
    context = {
        "catalogue": data,
        "catalogue_json": encoded.decode(),
        "language": language,
        "languages": i18n.LANGUAGE_NAMES,
        "t": i18n.translator(language),
        "n": i18n.number_formatter(language),
        "language_queries": i18n.language_queries(request.query_params.multi_items()),
        "messages_json": i18n.page_messages_json(language),
    }
    response = TEMPLATES.TemplateResponse(request, "index.html", context)
    response.headers["Vary"] = "Accept-Language"
    return response


def document_examples(openapi: dict[str, Any], fluids: FluidTable) -> None:
    """Put a real, short run in the OpenAPI document as the example answer of ``/simulate``."""
    example = SimulationRequest.model_validate(SIMULATION_EXAMPLE | {"max_points": EXAMPLE_POINTS})
    answer = orjson.loads(FastJSONResponse(without_truth(simulation_outcome(example, fluids, "body"))).body)
    for method in ("get", "post"):
        content = openapi["paths"]["/simulate"][method]["responses"]["200"]["content"]
        content.setdefault("application/json", {})["example"] = answer
