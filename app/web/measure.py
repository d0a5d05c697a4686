"""``POST /fit``: the request, its pricing and its answer (the model fitted to a measured record)."""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Literal, cast

import numpy as np
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator

from app.inference.fitting import DEFAULT_UNKNOWNS, UNKNOWNS, FitError, FitProblem, Prepared, fit, matching_fluids, prepare
from app.inference.reading import Measurement, MeasurementError, from_arrays, read_table
from app.inference.viscometer import BudgetLine, Input, ViscometerResult, measure
from app.model.drag import DRAG_LAWS, WIDE_RANGE_DRAG_LAW
from app.model.falling_ball import INERTIAL_CORRECTION_MAX_RE, STOKES_MAX_RE, FallingBall
from app.model.properties import ModelRangeError, NotAMixtureError
from app.model.sphere import Orientation
from app.simulation.auto import AUTO_DRAG_LAW
from app.simulation.budget import WorkLimits
from app.simulation.cost import (
    EXACT_SAMPLE_NS,
    FIXED_STAGE_NS,
    FIXED_STEP_NS,
    OWN_EXACT_SAMPLE_NS,
    REQUEST_OVERHEAD_S,
    SAFETY,
    CostEstimate,
)
from app.simulation.errors import RefusedError
from app.web import bounds
from app.web.choices import Identifier
from app.web.responses import FastJSONResponse
from app.web.runs import FluidTable, Job, fluid_at, unknown_fluid
from app.web.schemas import CUSTOM_FLUID, SphereFields, StrictModel, mass_fraction_field, quantity, temperature_field

MIN_FIT_POINTS = 5  # fewer points than this cannot carry four unknowns and a residual
MAX_FIT_POINTS = 100_000  # a phone at 240 fps for seven minutes; the fit's cost grows with it
RECORD_SPAN_MIN_S = 1e-6  # a microsecond: a record shorter than this is no oscillation a camera or a sensor takes
RECORD_POSITION_MAX_M = 1e3  # positions beyond a kilometre are a unit mistake, not a spring
MAX_FIT_TEXT_CHARACTERS = 6_000_000  # 100 000 rows of a few columns of 15-digit numbers
FIT_BODY_BYTES = 8 * 1024 * 1024  # the route's body limit: the largest text or arrays above, in JSON, with room
MAX_TEXT_EXTRA_LINES = 100  # a file's title, header and blank lines beyond its rows
POSITION_UNCERTAINTY_MIN_M = 1e-12  # a picometre: far below any position a lab measures
POSITION_UNCERTAINTY_MAX_M = 1e3  # ... and a kilometre far above: beyond either the weights only test floating point
MAX_FIT_EVALUATIONS = 2000  # trial motions of one fit, Jacobian columns included: a converged fit of 4 unknowns takes 100-200
MIN_FIT_EVALUATIONS_PER_UNKNOWN = 20  # fewer trial motions than this per unknown cannot converge: refuse instead
HERMITE_SAMPLE_NS = 40.0  # one interpolated sample of an RK4 trial motion (numpy, vectorized)
LEAST_SQUARES_NS = 25.0  # least squares' own work per point and unknown of a trial (its Jacobian and QR; measured 10-20)
OWN_EXACT_TRIAL_S = 4.7e-3  # one closed-form Basset motion: roots in 40 digits (measured 2.3-4.7 ms, the slowest taken)
RK4_STEP_FACTOR = 1.5  # a fit's RK4 trial against the cost model's step (its own allocations and divergence check)
MATCH_WITHIN_STANDARD_ERRORS = 2.0  # a fluid "is" the estimate when it lies within two combined standard errors (95 %)

TimeUnit = Literal["s", "ms", "us", "µs", "min"]  # the keys of app.inference.reading.TIME_UNITS (tested)
PositionUnit = Literal["m", "cm", "mm", "um", "µm", "in", "ft"]  # ... and of POSITION_UNITS
# The example's record: the default bead released 3 cm from rest in glycerin at 20 C, at 20 frames a second (closed form).
EXAMPLE_T_S: list[Any] = [
    0.0,
    0.05,
    0.1,
    0.15,
    0.2,
    0.25,
    0.3,
    0.35,
    0.4,
    0.45,
    0.5,
    0.55,
    0.6,
    0.65,
    0.7,
    0.75,
    0.8,
    0.85,
    0.9,
    0.95,
    1.0,
    1.05,
    1.1,
    1.15,
    1.2,
    1.25,
    1.3,
    1.35,
    1.4,
    1.45,
]
EXAMPLE_X_M: list[Any] = [
    0.03,
    0.02663,
    0.01833,
    0.00802,
    -0.0016,
    -0.00863,
    -0.01216,
    -0.01225,
    -0.00969,
    -0.00564,
    -0.00133,
    0.00226,
    0.00453,
    0.00529,
    0.00474,
    0.0033,
    0.00148,
    -0.00023,
    -0.00149,
    -0.00213,
    -0.00217,
    -0.00173,
    -0.00102,
    -0.00026,
    0.00038,
    0.00079,
    0.00093,
    0.00084,
    0.00059,
    0.00027,
]
UnknownName = Literal[
    "viscosity_pa_s",
    "spring_constant_n_per_m",
    "mass_kg",
    "drag_coefficient_cd",
    "initial_position_m",
    "initial_velocity_m_per_s",
    "time_offset_s",
    "equilibrium_offset_m",
]


class ArrayRecord(StrictModel):
    """A record as arrays: times [s] and positions [m]."""

    t_s: list[float] = Field(min_length=MIN_FIT_POINTS, max_length=MAX_FIT_POINTS, description="Times [s], increasing.")
    x_m: list[float] = Field(min_length=MIN_FIT_POINTS, max_length=MAX_FIT_POINTS, description="Positions [m], one per time.")


class TextRecord(StrictModel):
    """A record as the text of a file: Tracker's data export or a spreadsheet's CSV."""

    text: str = Field(min_length=1, max_length=MAX_FIT_TEXT_CHARACTERS, description="The file's text: a header (t, x, ...) and rows.")
    track: str | None = Field(None, max_length=200, description="The track to read where the file holds several (Tracker's name).")
    column: str | None = Field(None, max_length=200, description="The position column's name (default x; y for a vertical spring).")
    time_unit: TimeUnit | None = Field(None, description="The time column's unit where its header gives none (default s).")
    position_unit: PositionUnit | None = Field(None, description="The position column's unit where its header gives none (default m).")


class FitRequest(SphereFields):
    """A measured record and the sphere it shows: the known fields held fixed, the unknowns fitted."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "mass_kg": 0.05,
                    "radius_m": 0.01,
                    "spring_constant_n_per_m": 5.0,
                    "fluid": "glycerin",
                    "measurement": {"t_s": EXAMPLE_T_S, "x_m": EXAMPLE_X_M},
                    "unknowns": ["viscosity_pa_s", "initial_position_m", "initial_velocity_m_per_s", "equilibrium_offset_m"],
                }
            ]
        }
    )

    fluid: Identifier | None = Field(None, description="A fluid id from `GET /fluids` for the density (and the viscosity if known).")
    density_kg_m3: float | None = quantity(
        None,
        validate_default=True,
        ge=0.0,
        le=bounds.DENSITY_MAX_KG_M3,
        label="Fluid density",
        symbol="ρ",
        unit="kg/m³",
        description="The fluid's density without a fluid id.",
    )
    viscosity_pa_s: float | None = quantity(
        None,
        ge=0.0,
        le=bounds.VISCOSITY_MAX_PA_S,
        label="Viscosity",
        symbol="η",
        unit="Pa·s",
        description="The fluid's viscosity when it is known (not among the unknowns) and no fluid id gives it.",
    )
    temperature_c: float | None = temperature_field("The fluid's temperature [deg C].")
    mass_fraction: float | None = mass_fraction_field("A mixture's solute mass fraction.")
    measurement: ArrayRecord | TextRecord = Field(description="The record: `{t_s, x_m}` arrays, or `{text}` of a file.")
    unknowns: list[UnknownName] = Field(
        default_factory=lambda: cast(list[UnknownName], list(DEFAULT_UNKNOWNS)),
        min_length=1,
        max_length=len(UNKNOWNS),
        json_schema_extra={"uniqueItems": True},
        description="The parameters to find; every other field is held at its value.",
    )
    position_uncertainty_m: float | list[float] | None = Field(
        None, description="Standard uncertainty of each position [m] (one value, or one per point): makes chi-square meaningful."
    )
    invert: bool = Field(False, description="Negate the positions (Tracker's y points up; the model's vertical x points down).")
    time_offset_s: float = quantity(
        0.0, le=0.0, ge=-1e4, label="Time offset", unit="s", description="Release time before the first point [s] (<= 0)."
    )
    equilibrium_offset_m: float = quantity(
        0.0,
        ge=-1e3,
        le=1e3,
        label="Equilibrium offset",
        unit="m",
        description="Where the rest position lies in the record's coordinates [m].",
    )

    @field_validator("unknowns")
    @classmethod
    def _once(cls, value: list[str]) -> list[str]:
        if len(set(value)) != len(value):
            raise ValueError("each unknown at most once")
        return value

    @field_validator("position_uncertainty_m")
    @classmethod
    def _positive(cls, value: float | list[float] | None) -> float | list[float] | None:
        values = [value] if isinstance(value, float | int) else (value or [])
        if len(values) > MAX_FIT_POINTS:
            raise ValueError(f"at most {MAX_FIT_POINTS} uncertainties")
        if any(not (POSITION_UNCERTAINTY_MIN_M <= v <= POSITION_UNCERTAINTY_MAX_M) for v in values):
            raise ValueError(
                f"each position uncertainty must be >= {POSITION_UNCERTAINTY_MIN_M:g} m and <= {POSITION_UNCERTAINTY_MAX_M:g} m"
            )
        return value

    @field_validator("drag")
    @classmethod
    def _named_law(cls, value: str) -> str:
        if value == AUTO_DRAG_LAW:
            raise ValueError("name the law to fit: auto chooses by the motion, which is what the fit looks for")
        return value

    @field_validator("density_kg_m3")
    @classmethod
    def _one_density(cls, value: float | None, info: ValidationInfo) -> float | None:
        table = info.data.get("fluid") not in (None, CUSTOM_FLUID)
        if table and value is not None:
            raise ValueError("give either a fluid id or the density, not both")
        if not table and value is None:
            raise ValueError("give the fluid's density, or a fluid id from GET /fluids")
        return value

    @field_validator("unknowns")
    @classmethod
    def _viscosity_known(cls, value: list[str], info: ValidationInfo) -> list[str]:
        table = info.data.get("fluid") not in (None, CUSTOM_FLUID)
        if "viscosity_pa_s" not in value and info.data.get("viscosity_pa_s") is None and not table:
            raise ValueError("the viscosity is neither known (viscosity_pa_s, or a fluid id) nor among the unknowns")
        return value


class Estimate(BaseModel):
    """One unknown's estimate."""

    value: float
    standard_error: float | None = Field(description="From the covariance; null where the data do not determine it.")
    unit: str
    at_bound: bool


class QuickEstimateBody(BaseModel):
    """The estimate by hand: period, logarithmic decrement, damping ratio and (Stokes) viscosity."""

    equilibrium_m: float
    peaks: int
    period_s: float | None
    logarithmic_decrement: float | None
    damping_ratio: float | None
    natural_angular_frequency_rad_per_s: float | None
    slow_decay_rate_per_s: float | None
    viscosity_pa_s: float | None
    note: str


class MatchingFluid(BaseModel):
    """A table fluid whose viscosity at the stated temperature lies within the estimate's uncertainty."""

    id: str
    name: str
    viscosity_pa_s: float
    standard_errors_away: float


class RecordSummary(BaseModel):
    """How the record was read."""

    points: int
    skipped_rows: int
    time_column: str
    position_column: str
    track: str | None
    delimiter: str | None
    decimal: str
    time_unit: str
    position_unit: str
    sign_convention: str


class FitResponse(BaseModel):
    """The fitted unknowns with their uncertainties, the fit's statistics, the model and residuals on the data's times."""

    parameters: dict[str, Any]
    measurement: RecordSummary
    estimates: dict[str, Estimate]
    correlation: dict[str, Any] = Field(description="`unknowns` (the order) and `matrix`, the estimates' correlation coefficients.")
    statistics: dict[str, float | int | None]
    uncertainty_basis: Literal["position_uncertainty_m", "residual_variance"]
    quick_estimate: QuickEstimateBody
    matching_fluids: list[MatchingFluid] | None = Field(description="Null when the viscosity was not among the unknowns.")
    t_s: list[float]
    x_m: list[float] = Field(description="The record's positions as fitted (after unit conversion and invert) [m].")
    model_x_m: list[float]
    residuals_m: list[float]
    converged: bool
    evaluations: int
    warnings: list[str]


def _record(request: FitRequest) -> Measurement:
    record = request.measurement
    default_column = "y" if request.orientation == Orientation.VERTICAL else "x"
    try:
        if isinstance(record, ArrayRecord):
            measurement = from_arrays(record.t_s, record.x_m)
        else:
            lines = record.text.count("\n") + 1
            if lines > MAX_FIT_POINTS + MAX_TEXT_EXTRA_LINES:
                raise RefusedError("measurement.text", f"{lines} lines; at most {MAX_FIT_POINTS} rows are read", "out_of_range")
            measurement = read_table(
                record.text,
                column=record.column,
                track=record.track,
                time_unit=record.time_unit,
                position_unit=record.position_unit,
                default_column=default_column if record.column is None else record.column,
            )
    except MeasurementError as exc:
        field = "t_s" if isinstance(record, ArrayRecord) else "text"
        raise RefusedError(f"measurement.{field}", str(exc), "unreadable") from exc
    n = measurement.t_s.size
    if not MIN_FIT_POINTS <= n <= MAX_FIT_POINTS:
        skipped = f" ({measurement.skipped_rows} rows skipped for an empty cell)" if measurement.skipped_rows else ""
        raise RefusedError("measurement", f"{n} points read{skipped}; allowed: {MIN_FIT_POINTS} to {MAX_FIT_POINTS}", "out_of_range")
    span = float(measurement.t_s[-1] - measurement.t_s[0])
    if not RECORD_SPAN_MIN_S <= span <= bounds.DURATION_MAX_S:
        message = f"the record spans {span:.3g} s; allowed: {RECORD_SPAN_MIN_S:g} to {bounds.DURATION_MAX_S:g} s (check the time unit)"
        raise RefusedError("measurement", message, "out_of_range")
    largest = float(np.max(np.abs(measurement.x_m)))
    if largest > RECORD_POSITION_MAX_M:
        message = f"a position of {largest:.3g} m; allowed: |x| <= {RECORD_POSITION_MAX_M:g} m (check the position unit)"
        raise RefusedError("measurement", message, "out_of_range")
    if request.invert:
        measurement = dataclasses.replace(measurement, x_m=-measurement.x_m, inverted=True)
    return measurement


def _sigma(request: FitRequest, points: int) -> np.ndarray | None:
    value = request.position_uncertainty_m
    if value is None:
        return None
    if isinstance(value, list):
        if len(value) != points:
            raise RefusedError(
                "position_uncertainty_m",
                f"{len(value)} uncertainties for {points} points read: give one value, or one per point",
                "out_of_range",
            )
        return np.asarray(value, dtype=float)
    return np.full(points, float(value))


def fit_problem(request: FitRequest, table: FluidTable) -> tuple[FitProblem, dict[str, Any] | None]:
    """The fit's problem (the system at the known values, the record) and the table fluid it names, if any."""
    fluid: dict[str, Any] | None = None
    if request.fluid not in (None, CUSTOM_FLUID):
        entry = table.get(request.fluid or "")
        if entry is None:
            raise unknown_fluid("body", ("fluid",))
        fluid = fluid_at(entry, request.temperature_c, request.mass_fraction).model_dump()
    density = fluid["density_kg_m3"] if fluid else request.density_kg_m3
    viscosity = request.viscosity_pa_s if request.viscosity_pa_s is not None else (fluid["viscosity_pa_s"] if fluid else 1e-3)
    system = request.system(viscosity, float(density or 0.0))
    measurement = _record(request)
    problem = FitProblem(
        system=system,
        measurement=measurement,
        unknowns=tuple(request.unknowns),
        sigma_m=_sigma(request, int(measurement.t_s.size)),
        time_offset_s=request.time_offset_s,
        equilibrium_offset_m=request.equilibrium_offset_m,
    )
    return problem, fluid


def evaluation_seconds(problem: FitProblem, prepared: Prepared) -> float:
    """One trial motion's CPU seconds on the record's times (the closed form, or RK4 at the fit's own step and its
    interpolation), with least squares' share of it (a Jacobian column per unknown over every point)."""
    system, n = problem.system, problem.points
    law = system.drag_law
    solver_share = n * len(problem.unknowns) * LEAST_SQUARES_NS * 1e-9
    if system.has_exact_solution:
        if law.classical_closed_form:
            return n * EXACT_SAMPLE_NS * 1e-9 + solver_share
        return OWN_EXACT_TRIAL_S + n * OWN_EXACT_SAMPLE_NS * 1e-9 + solver_share
    steps = prepared.span_s / prepared.step_s
    per_step = RK4_STEP_FACTOR * (4 * (FIXED_STAGE_NS + law.cost_per_evaluation_ns) + FIXED_STEP_NS)
    return (steps * per_step + n * HERMITE_SAMPLE_NS) * 1e-9 + solver_share


def fit_job(request: FitRequest, table: FluidTable, limits: WorkLimits) -> Job:
    """The fit, priced: its trial motions are counted before it starts, and refused if too few fit the budget."""
    problem, fluid = fit_problem(request, table)
    try:
        prepared = prepare(problem)
    except FitError as exc:
        raise RefusedError(exc.field, str(exc), "unavailable") from exc
    per_evaluation = evaluation_seconds(problem, prepared) * SAFETY
    allowed = int(min(MAX_FIT_EVALUATIONS, (limits.cpu_seconds - REQUEST_OVERHEAD_S) / max(per_evaluation, 1e-12)))
    needed = MIN_FIT_EVALUATIONS_PER_UNKNOWN * (len(request.unknowns) + 1)
    cost = CostEstimate()
    cost.add("fit", min(allowed, MAX_FIT_EVALUATIONS) * per_evaluation, "measurement")
    cost.add("request", REQUEST_OVERHEAD_S, "measurement")
    if allowed < needed:
        raise RefusedError(
            "measurement",
            f"a trial motion over these {problem.points} points costs about {per_evaluation * 1e3:.2g} ms; the fit needs at least "
            f"{needed} of them and {limits.cpu_seconds:g} s allows {max(allowed, 0)}: fewer points, a shorter record or fewer unknowns",
        )

    def work(cancel: np.ndarray) -> Response:
        try:
            result = fit(problem, allowed, cancel, prepared)
        except FitError as exc:
            raise RefusedError(exc.field, str(exc), "unavailable") from exc
        return FastJSONResponse(_answer(request, problem, result, fluid, table))

    return Job(cost, work)


def _answer(request: FitRequest, problem: FitProblem, result: Any, fluid: dict[str, Any] | None, table: FluidTable) -> dict[str, Any]:
    measurement = problem.measurement
    estimates = {
        name: {
            "value": value,
            "standard_error": result.standard_errors[name],
            "unit": UNKNOWNS[name].unit,
            "at_bound": result.at_bound[name],
        }
        for name, value in result.values.items()
    }
    matches = None
    if "viscosity_pa_s" in result.values:
        candidates = []
        for entry in table.values():
            try:
                at = entry.at(request.temperature_c)
            except (ModelRangeError, NotAMixtureError):
                continue
            candidates.append((at.id, at.name, at.viscosity_pa_s, at.viscosity_uncertainty))
        matches = matching_fluids(
            result.values["viscosity_pa_s"], result.standard_errors["viscosity_pa_s"], candidates, MATCH_WITHIN_STANDARD_ERRORS
        )
    quick = result.quick
    sign = "inverted: the file's positions negated" if measurement.inverted else "as in the file"
    parameters = request.model_dump(mode="json", exclude={"measurement", "position_uncertainty_m"}) | {"fluid": fluid or request.fluid}
    finite = [[None if c is None or not math.isfinite(c) else c for c in row] for row in result.correlation]
    return {
        "parameters": parameters,
        "measurement": {
            "points": int(measurement.t_s.size),
            "skipped_rows": measurement.skipped_rows,
            "time_column": measurement.time_column,
            "position_column": measurement.position_column,
            "track": measurement.track,
            "delimiter": measurement.delimiter,
            "decimal": measurement.decimal,
            "time_unit": measurement.time_unit,
            "position_unit": measurement.position_unit,
            "sign_convention": sign,
        },
        "estimates": estimates,
        "correlation": {"unknowns": list(result.values), "matrix": finite},
        "statistics": result.statistics,
        "uncertainty_basis": result.uncertainty_basis,
        "quick_estimate": dataclasses.asdict(quick),
        "matching_fluids": matches,
        "t_s": measurement.t_s,
        "x_m": measurement.x_m,
        "model_x_m": result.model_x_m,
        "residuals_m": result.residuals_m,
        "converged": result.converged,
        "evaluations": result.evaluations,
        "warnings": result.warnings,
    }


# --- POST /falling-ball ------------------------------------------------------------------------------------


def _length(default: Any, label: str, description: str, *, positive: bool = True) -> Any:
    """A length field [m] of the viscometer, at most :data:`FALLING_BALL_LENGTH_MAX_M`."""
    if positive:
        return quantity(default, gt=0.0, le=FALLING_BALL_LENGTH_MAX_M, label=label, unit="m", description=description)
    return quantity(default, ge=0.0, le=FALLING_BALL_LENGTH_MAX_M, label=label, unit="m", description=description)


def _density(default: Any, label: str, description: str, **extra: Any) -> Any:
    """A density field [kg/m^3] of the viscometer."""
    return quantity(default, ge=0.0, le=bounds.DENSITY_MAX_KG_M3, label=label, unit="kg/m³", description=description, **extra)


FALLING_BALL_LENGTH_MAX_M = 10.0  # a 10 m column: beyond any laboratory viscometer
FALLING_BALL_SPEED_MAX_M_PER_S = 100.0  # far above any terminal speed in a liquid
FALLING_BALL_TIME_MAX_S = 1e6  # eleven days: a ball in bitumen
STANDARD_GRAVITY = 9.80665


class FallingBallRequest(StrictModel):
    """A ball timed at its terminal speed in a liquid column, each input with its standard uncertainty."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "radius_m": 0.001,
                    "radius_uncertainty_m": 5e-6,
                    "ball_density_kg_m3": 7800.0,
                    "fluid": "glycerin",
                    "tube_radius_m": 0.02,
                    "tube_length_m": 0.3,
                    "fall_distance_m": 0.1,
                    "fall_time_s": 9.2,
                    "fall_time_uncertainty_s": 0.1,
                }
            ]
        }
    )

    radius_m: float = quantity(
        ..., ge=bounds.RADIUS_MIN_M, le=FALLING_BALL_LENGTH_MAX_M, label="Ball radius", unit="m", description="The ball's radius r."
    )
    radius_uncertainty_m: float = _length(0.0, "Ball radius uncertainty", "Its standard uncertainty.", positive=False)
    ball_density_kg_m3: float = _density(..., "Ball density", "The ball's density rho_s.")
    ball_density_uncertainty_kg_m3: float = _density(0.0, "Ball density uncertainty", "Its standard uncertainty.")
    fluid: Identifier | None = Field(
        None, description="A fluid id from `GET /fluids`: the liquid's density, and the table to compare with."
    )
    density_kg_m3: float | None = _density(None, "Fluid density", "The liquid's density, without a fluid id.", validate_default=True)
    density_uncertainty_kg_m3: float | None = _density(
        None, "Fluid density uncertainty", "Its standard uncertainty (default: a table model's)."
    )
    temperature_c: float | None = temperature_field("The liquid's temperature [deg C].")
    temperature_uncertainty_c: float = quantity(
        0.0,
        ge=0.0,
        le=100.0,
        label="Temperature uncertainty",
        unit="°C",
        description="Its standard uncertainty (a table fluid with a model).",
    )
    mass_fraction: float | None = mass_fraction_field("A mixture's solute mass fraction.")
    tube_radius_m: float | None = _length(None, "Tube radius", "The tube's inner radius R, the ball on its axis (none: unbounded).")
    tube_radius_uncertainty_m: float = _length(0.0, "Tube radius uncertainty", "Its standard uncertainty.", positive=False)
    tube_length_m: float | None = _length(None, "Column height", "The liquid column's height H, for Ladenburg's end correction.")
    fall_distance_m: float | None = _length(None, "Fall distance", "The distance between the marks, timed at terminal speed.")
    fall_distance_uncertainty_m: float = _length(0.0, "Fall distance uncertainty", "Its standard uncertainty.", positive=False)
    fall_time_s: float | None = quantity(
        None, gt=0.0, le=FALLING_BALL_TIME_MAX_S, label="Fall time", unit="s", description="The time between the marks."
    )
    fall_time_uncertainty_s: float = quantity(
        0.0, ge=0.0, le=FALLING_BALL_TIME_MAX_S, label="Fall time uncertainty", unit="s", description="Its standard uncertainty (timing)."
    )
    terminal_speed_m_per_s: float | None = quantity(
        None,
        gt=0.0,
        le=FALLING_BALL_SPEED_MAX_M_PER_S,
        validate_default=True,
        label="Terminal speed",
        unit="m/s",
        description="The measured terminal speed (or give a fall distance and time).",
    )
    terminal_speed_uncertainty_m_per_s: float = quantity(
        0.0, ge=0.0, le=FALLING_BALL_SPEED_MAX_M_PER_S, label="Speed uncertainty", unit="m/s", description="Its standard uncertainty."
    )
    gravity_m_per_s2: float = quantity(
        STANDARD_GRAVITY, gt=0.0, le=bounds.GRAVITY_MAX_M_PER_S2, label="Gravity", symbol="g", unit="m/s²", description="g."
    )

    @field_validator("density_kg_m3")
    @classmethod
    def _one_density(cls, value: float | None, info: ValidationInfo) -> float | None:
        if info.data.get("fluid") is not None and value is not None:
            raise ValueError("give either a fluid id or the density, not both")
        if info.data.get("fluid") is None and value is None:
            raise ValueError("give the liquid's density, or a fluid id from GET /fluids")
        return value

    @field_validator("tube_radius_m")
    @classmethod
    def _wider(cls, value: float | None, info: ValidationInfo) -> float | None:
        radius = info.data.get("radius_m")
        if value is not None and radius is not None and value <= radius:
            raise ValueError("the tube must be wider than the ball (tube_radius_m > radius_m)")
        return value

    @field_validator("terminal_speed_m_per_s")
    @classmethod
    def _one_speed(cls, value: float | None, info: ValidationInfo) -> float | None:
        timed = [info.data.get(name) is not None for name in ("fall_distance_m", "fall_time_s")]
        if value is not None and any(timed):
            raise ValueError("give the terminal speed, or a fall distance and time, not both")
        if value is None and not all(timed):
            raise ValueError("give the terminal speed, or both fall_distance_m and fall_time_s")
        return value


TEMPERATURE_STEP_C = 0.1  # the slope d(eta)/dT is taken over at most +-0.1 K (one-sided at the model's range's end)
FALLING_BALL_COST_S = 0.05  # the inversion, its sensitivities and the simulated fall: measured 5-20 ms


class BudgetEntry(BaseModel):
    """One input's share of the viscosity's uncertainty."""

    input: str
    value: float
    standard_uncertainty: float
    unit: str
    sensitivity: float | None = Field(description="d(eta)/d(input) [Pa s per the input's unit].")
    contribution_pa_s: float | None
    share: float | None = Field(description="Its fraction of the combined variance.")


class FallingBallResponse(BaseModel):
    """The viscosity from the ball's terminal speed, its uncertainty budget, the flow, and the simulated fall."""

    parameters: dict[str, Any]
    viscosity_pa_s: float | None
    standard_uncertainty_pa_s: float | None
    relative_uncertainty: float | None
    stokes_viscosity_pa_s: float | None = Field(description="Stokes' law alone (with the wall and end corrections).")
    terminal_speed_m_per_s: float
    reynolds_number: float | None
    stokes_holds: bool = Field(description=f"Re <= {STOKES_MAX_RE:g}: Oseen's correction under 2 %.")
    wall_correction: float
    end_correction: float
    budget: list[BudgetEntry]
    simulated_terminal_speed_m_per_s: float | None = Field(description="The forward simulation's terminal speed at the result.")
    acceleration_time_s: float | None = Field(description="From rest to 99 % of the terminal speed, simulated.")
    acceleration_distance_m: float | None = Field(description="... and the distance it takes: start the timing below it.")
    matching_fluids: list[MatchingFluid]
    warnings: list[str]


def _table_fluid(request: FallingBallRequest, table: FluidTable) -> tuple[Any, dict[str, Any] | None]:
    if request.fluid is None:
        return None, None
    entry = table.get(request.fluid)
    if entry is None:
        raise unknown_fluid("body", ("fluid",))
    return entry, fluid_at(entry, request.temperature_c, request.mass_fraction).model_dump()


def falling_ball_job(request: FallingBallRequest, table: FluidTable) -> Job:
    """The viscometer's reduction, priced at its fixed cost."""
    entry, fluid = _table_fluid(request, table)
    density = float(fluid["density_kg_m3"] if fluid else request.density_kg_m3 or 0.0)
    density_u = request.density_uncertainty_kg_m3
    if density_u is None:
        density_u = density * float(fluid.get("density_uncertainty") or 0.0) if fluid else 0.0
    if request.ball_density_kg_m3 <= density:
        raise RefusedError(
            "ball_density_kg_m3", f"the ball must be denser than the liquid ({density:g} kg/m³) to fall through it", "out_of_range"
        )
    cost = CostEstimate()
    cost.add("falling_ball", FALLING_BALL_COST_S, "radius_m")

    def ball(v: dict[str, float]) -> FallingBall:
        return FallingBall(
            radius_m=v["radius_m"],
            ball_density_kg_m3=v["ball_density_kg_m3"],
            fluid_density_kg_m3=v["density_kg_m3"],
            gravity_m_per_s2=request.gravity_m_per_s2,
            tube_radius_m=v.get("tube_radius_m"),
            tube_length_m=request.tube_length_m,
        )

    def speed(v: dict[str, float]) -> float:
        return v["terminal_speed_m_per_s"] if "terminal_speed_m_per_s" in v else v["fall_distance_m"] / v["fall_time_s"]

    inputs = [
        Input("radius_m", request.radius_m, request.radius_uncertainty_m, "m"),
        Input("ball_density_kg_m3", request.ball_density_kg_m3, request.ball_density_uncertainty_kg_m3, "kg/m³"),
        Input("density_kg_m3", density, density_u, "kg/m³"),
    ]
    if request.tube_radius_m is not None:
        inputs.append(Input("tube_radius_m", request.tube_radius_m, request.tube_radius_uncertainty_m, "m"))
    if request.terminal_speed_m_per_s is not None:
        inputs.append(Input("terminal_speed_m_per_s", request.terminal_speed_m_per_s, request.terminal_speed_uncertainty_m_per_s, "m/s"))
    else:
        inputs.append(Input("fall_distance_m", float(request.fall_distance_m or 0.0), request.fall_distance_uncertainty_m, "m"))
        inputs.append(Input("fall_time_s", float(request.fall_time_s or 0.0), request.fall_time_uncertainty_s, "s"))

    def work(cancel: np.ndarray) -> Response:  # noqa: ARG001 (a few milliseconds: nothing to cancel)
        extra = _temperature_line(request, entry, ball, speed, inputs)
        try:
            result = measure(ball, speed, inputs, extra)
        except ValueError as exc:
            raise RefusedError("terminal_speed_m_per_s", f"no viscosity explains this fall: {exc}", "unavailable") from exc
        if math.isfinite(result.viscosity_pa_s) and result.reynolds_number > INERTIAL_CORRECTION_MAX_RE:
            raise RefusedError(
                "terminal_speed_m_per_s",
                f"Re = {result.reynolds_number:.3g} at this speed, beyond {INERTIAL_CORRECTION_MAX_RE:g} where any drag correction holds: "
                "the fall is not viscous; a falling-ball viscometer needs Re well below 1",
                "unavailable",
            )
        if not math.isfinite(result.viscosity_pa_s):
            raise RefusedError(
                "terminal_speed_m_per_s",
                "the drag at this speed would exceed the ball's weight at any viscosity: the fall is not viscous (Re far too high)",
                "unavailable",
            )
        return FastJSONResponse(_falling_answer(request, result, table, fluid))

    return Job(cost, work)


def _temperature_line(request: FallingBallRequest, entry: Any, ball: Any, speed: Any, inputs: list[Input]) -> list[BudgetLine]:
    """The temperature's contribution: how far the liquid's own viscosity moves per kelvin in its model (a central
    difference over +-u_T, one-sided at the end of the model's range), times u_T, applied to the result."""
    u = request.temperature_uncertainty_c
    if entry is None or u <= 0.0 or entry.model is None:
        return []
    here = request.temperature_c if request.temperature_c is not None else entry.temperature_c
    low, high = entry.at(None, request.mass_fraction).temperature_range_c
    h = min(u, TEMPERATURE_STEP_C)
    above, below = min(here + h, high), max(here - h, low)
    if above <= below:
        return []
    try:
        up, down = (entry.at(t, request.mass_fraction).viscosity_pa_s for t in (above, below))
    except (ModelRangeError, NotAMixtureError):
        return []
    centre = entry.at(here, request.mass_fraction).viscosity_pa_s
    relative_slope = (up - down) / (above - below) / centre  # d ln(eta) / dT of the liquid [1/K]
    eta = ball({i.name: i.value for i in inputs}).viscosity_pa_s(speed({i.name: i.value for i in inputs}))
    slope = relative_slope * eta
    return [BudgetLine("temperature_c", here, u, "°C", slope, abs(slope) * u, 0.0)]


def _falling_answer(
    request: FallingBallRequest, result: ViscometerResult, table: FluidTable, fluid: dict[str, Any] | None
) -> dict[str, Any]:
    warnings: list[str] = []
    if not result.stokes_holds:
        warnings.append(
            f"Re = {result.reynolds_number:.3g} is above {STOKES_MAX_RE:g}: Stokes' law alone would be off by "
            f"{result.stokes_viscosity_pa_s / result.viscosity_pa_s - 1:.1%}; the result includes {DRAG_LAWS[WIDE_RANGE_DRAG_LAW].prose}"
        )
    apparatus = FallingBall(request.radius_m, request.ball_density_kg_m3, 1.0, 1.0, request.tube_radius_m)
    wall = apparatus.wall_warning()
    if wall:
        warnings.append(f"tube: {wall}")
    if request.fall_distance_m is not None and result.acceleration_distance_m > 0.1 * request.fall_distance_m:
        warnings.append(
            f"the ball needs {result.acceleration_distance_m:.3g} m to reach 99 % of its terminal speed: "
            "start the timing at least that far below the release"
        )
    candidates = []
    for entry in table.values():
        try:
            at = entry.at(request.temperature_c)
        except (ModelRangeError, NotAMixtureError):
            continue
        candidates.append((at.id, at.name, at.viscosity_pa_s, at.viscosity_uncertainty))
    matches = matching_fluids(result.viscosity_pa_s, result.standard_uncertainty_pa_s, candidates, MATCH_WITHIN_STANDARD_ERRORS)
    eta = result.viscosity_pa_s
    return {
        "parameters": request.model_dump(mode="json") | {"fluid": fluid or request.fluid},
        "viscosity_pa_s": eta,
        "standard_uncertainty_pa_s": result.standard_uncertainty_pa_s,
        "relative_uncertainty": result.standard_uncertainty_pa_s / eta if eta > 0 else None,
        "stokes_viscosity_pa_s": result.stokes_viscosity_pa_s,
        "terminal_speed_m_per_s": result.terminal_speed_m_per_s,
        "reynolds_number": result.reynolds_number,
        "stokes_holds": result.stokes_holds,
        "wall_correction": result.wall_correction,
        "end_correction": result.end_correction,
        "budget": [dataclasses.asdict(line) for line in result.budget],
        "simulated_terminal_speed_m_per_s": result.simulated_terminal_speed_m_per_s,
        "acceleration_time_s": result.acceleration_time_s,
        "acceleration_distance_m": result.acceleration_distance_m,
        "matching_fluids": matches,
        "warnings": warnings,
    }
