"""The API contract: request and response models. Units are in every field name; bounds live in ``Field(...)``.

Request bodies are validated strictly (JSON types as the schema states them: no ``"0.5"`` for a
number, no ``0`` for ``false``); the GET query of ``/simulate`` is the same model read leniently
from strings. Choices of drag law and method come from their registries at validation time.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator
from pydantic.config import JsonDict

from app.model.containers import CONTAINERS, UNBOUNDED, Placement
from app.model.drag import DEFAULT_DRAG_LAW, DRAG_LAWS
from app.model.fluids import Fluid
from app.model.regimes import Regime
from app.model.sphere import Orientation, SphereOnSpring
from app.simulation.auto import AUTO_DRAG_LAW
from app.simulation.methods import integrator_names, method_names
from app.web import bounds
from app.web.choices import NAME, Identifier, RegistryChoice

CUSTOM_FLUID = "custom"
CATALOGUE_PATH = "GET /catalogue"
MAX_FLUIDS_PER_COMPARISON = 256  # far above the table's size; the table itself bounds the list (unknown ids are refused)

DragLawName = Annotated[str, NAME, RegistryChoice(lambda: DRAG_LAWS, "drag law", f"{CATALOGUE_PATH} (drag_laws)")]
MethodName = Annotated[str, NAME, RegistryChoice(method_names, "method", f"{CATALOGUE_PATH} (methods)")]
IntegratorName = Annotated[str, NAME, RegistryChoice(integrator_names, "integrator", f"{CATALOGUE_PATH} (fixed_step or adaptive methods)")]
TruthName = Literal["exact", "reference"]
DragChoice = Annotated[str, NAME, RegistryChoice(lambda: (*DRAG_LAWS, AUTO_DRAG_LAW), "drag law", f"{CATALOGUE_PATH} (drag_laws), or auto")]
ContainerName = Annotated[str, NAME, RegistryChoice(lambda: CONTAINERS, "container", f"{CATALOGUE_PATH} (containers)")]

SIMULATION_EXAMPLE: dict[str, Any] = {
    "mass_kg": 0.5,
    "radius_m": 0.05,
    "spring_constant_n_per_m": 10.0,
    "initial_position_m": 0.1,
    "initial_velocity_m_per_s": 0.0,
    "duration_s": 10.0,
    "time_step_s": 0.01,
    "fluid": bounds.EXAMPLE_FLUID,
    "methods": ["rk4", "rk45", "exact"],
    "rtol": 1e-6,
    "atol": 1e-9,
    "max_points": 200,
}


def quantity(default: Any, *, label: str, symbol: str = "", unit: str = "", description: str, **constraints: Any) -> Any:
    """A request field with its label, symbol and unit (as ``title``, ``x-symbol``, ``x-unit`` in the schema) and its bounds."""
    extra: JsonDict = {key: value for key, value in (("x-symbol", symbol), ("x-unit", unit)) if value}
    return Field(default, title=label, description=description, json_schema_extra=extra or None, **constraints)


def temperature_field(description: str) -> Any:
    """A table fluid's temperature [deg C], its properties then from its model."""
    return quantity(None, ge=-273.15, le=bounds.TEMPERATURE_MAX_C, label="Temperature", symbol="T", unit="°C", description=description)


def mass_fraction_field(description: str) -> Any:
    """A mixture's solute mass fraction [kg/kg]."""
    return quantity(None, ge=0.0, le=1.0, label="Mass fraction", symbol="w", unit="kg/kg", description=description)


class StrictModel(BaseModel):
    """Refuses unknown fields, non-finite numbers, and true/false where a number belongs; JSON types strictly."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True)

    @field_validator("*", mode="before")
    @classmethod
    def _json_numbers(cls, value: Any, info: ValidationInfo) -> Any:
        """No true/false where a number belongs; an integral float such as 4.0 is an integer, as in JSON Schema."""
        annotation = cls.model_fields[info.field_name].annotation if info.field_name else None
        if isinstance(value, bool) and annotation is not bool:
            raise ValueError("expected a number or a string, not true or false")
        if annotation is int and isinstance(value, float) and value.is_integer():
            return int(value)
        return value


class SphereFields(StrictModel):
    """The sphere, the spring, the drag law and the orientation."""

    mass_kg: float = quantity(
        bounds.DEFAULT_MASS_KG,
        ge=bounds.MASS_MIN_KG,
        le=bounds.MASS_MAX_KG,
        label="Mass",
        symbol="m",
        unit="kg",
        description="Sphere mass m [kg].",
    )
    radius_m: float = quantity(
        bounds.DEFAULT_RADIUS_M,
        ge=bounds.RADIUS_MIN_M,
        le=bounds.RADIUS_MAX_M,
        label="Radius",
        symbol="r",
        unit="m",
        description="Sphere radius r [m].",
    )
    spring_constant_n_per_m: float = quantity(
        bounds.DEFAULT_SPRING_CONSTANT_N_PER_M,
        ge=bounds.SPRING_CONSTANT_MIN_N_PER_M,
        le=bounds.SPRING_CONSTANT_MAX_N_PER_M,
        label="Spring constant",
        symbol="k",
        unit="N/m",
        description="Spring constant k [N/m].",
    )
    initial_position_m: float = quantity(
        bounds.DEFAULT_INITIAL_POSITION_M,
        ge=-bounds.POSITION_MAX_ABS_M,
        le=bounds.POSITION_MAX_ABS_M,
        label="Initial position",
        symbol="x₀",
        unit="m",
        description="Displacement at t = 0 from the spring's unloaded length (vertical: downward, not from the loaded equilibrium), "
        "x0 [m].",
    )
    initial_velocity_m_per_s: float = quantity(
        bounds.DEFAULT_INITIAL_VELOCITY_M_PER_S,
        ge=-bounds.VELOCITY_MAX_ABS_M_PER_S,
        le=bounds.VELOCITY_MAX_ABS_M_PER_S,
        label="Initial velocity",
        symbol="v₀",
        unit="m/s",
        description="Velocity at t = 0, v0 [m/s]; 0 means pulled, held and released.",
    )
    spring_mass_kg: float = quantity(
        0.0,
        ge=0.0,
        le=bounds.MASS_MAX_KG,
        label="Spring mass",
        symbol="m_s",
        unit="kg",
        description="The spring's own mass m_s [kg]: a third of it adds to the inertia, half its weight to the load (Rayleigh).",
    )
    drag: DragChoice = Field(
        DEFAULT_DRAG_LAW,
        title="Drag law",
        description="Drag law, by name; `GET /catalogue` lists each with its formula, its Reynolds range and its reference. "
        "`auto`: the law the Reynolds number of its own motion says holds (reported in `system.drag_law`).",
    )
    drag_coefficient_cd: float = quantity(
        bounds.DEFAULT_DRAG_COEFFICIENT_CD,
        ge=bounds.DRAG_COEFFICIENT_CD_MIN,
        le=bounds.DRAG_COEFFICIENT_CD_MAX,
        label="Drag coefficient",
        symbol="C_d",
        unit="1",
        description="C_d of the quadratic law (0.47 for a smooth sphere in the Newton regime).",
    )
    added_mass: bool = Field(
        False,
        title="Added mass: half the displaced fluid moves with the sphere",
        description="Add half the displaced fluid mass to the inertia (potential-flow added mass).",
    )
    orientation: Orientation = Field(
        Orientation.HORIZONTAL,
        strict=False,
        title="Orientation",
        description="`horizontal` (gravity normal to the motion) or `vertical` (gravity and buoyancy act; x is measured downward).",
    )
    gravity_m_per_s2: float = quantity(
        bounds.DEFAULT_GRAVITY_M_PER_S2,
        ge=0.0,
        le=bounds.GRAVITY_MAX_M_PER_S2,
        label="Gravity",
        symbol="g",
        unit="m/s²",
        description="Gravity for the vertical orientation [m/s^2] (`GET /catalogue` lists presets for the planets).",
    )
    container: ContainerName = Field(
        "none",
        title="Container",
        description="A boundary that raises the Stokes drag: `none`, `wall` (a plane wall, motion parallel to it; give "
        "wall_distance_m) or `cylinder` (a tank, the sphere moving along its axis; give container_radius_m).",
    )
    wall_distance_m: float | None = quantity(
        None,
        gt=0.0,
        validate_default=True,
        le=bounds.CONTAINER_SIZE_MAX_M,
        label="Wall distance",
        symbol="h",
        unit="m",
        description="container=wall: distance from the sphere's centre to the wall, h > r [m].",
    )
    container_radius_m: float | None = quantity(
        None,
        gt=0.0,
        validate_default=True,
        le=bounds.CONTAINER_SIZE_MAX_M,
        label="Tank radius",
        symbol="R",
        unit="m",
        description="container=cylinder: the tank's inner radius, R > r [m].",
    )

    @field_validator("wall_distance_m", "container_radius_m")
    @classmethod
    def _container_size(cls, value: float | None, info: ValidationInfo) -> float | None:
        """A size for the chosen container only, and larger than the sphere's radius."""
        chosen = CONTAINERS.get(info.data.get("container", "none"))
        wanted = chosen is not None and chosen.size_field == info.field_name
        if value is None and wanted:
            raise ValueError(
                f"container={chosen.name} needs {info.field_name}, the {chosen.size_description}; "  # type: ignore[union-attr]
                f"allowed: radius_m < {info.field_name} <= {bounds.CONTAINER_SIZE_MAX_M:g}"
            )
        if value is not None and not wanted:
            owner = next(c.name for c in CONTAINERS.values() if c.size_field == info.field_name)
            raise ValueError(f"{info.field_name} is the size of container={owner}; it is not used here")
        radius = info.data.get("radius_m")
        if value is not None and radius is not None and value <= radius:
            raise ValueError(
                f"must exceed radius_m = {radius:g} m (the sphere would be inside the boundary); "
                f"allowed: {radius:g} < {info.field_name} <= {bounds.CONTAINER_SIZE_MAX_M:g}"
            )
        return value

    def placement(self) -> Placement:
        """The container and its size."""
        container = CONTAINERS[self.container]
        if container.size_field is None:
            return UNBOUNDED
        return Placement(container, getattr(self, container.size_field))

    def system(self, viscosity_pa_s: float, density_kg_m3: float) -> SphereOnSpring:
        """The physical system of these fields in a fluid of the given properties."""
        return SphereOnSpring(
            mass_kg=self.mass_kg,
            radius_m=self.radius_m,
            spring_constant_n_per_m=self.spring_constant_n_per_m,
            viscosity_pa_s=viscosity_pa_s,
            fluid_density_kg_m3=density_kg_m3,
            initial_position_m=self.initial_position_m,
            initial_velocity_m_per_s=self.initial_velocity_m_per_s,
            drag_law=DRAG_LAWS[DEFAULT_DRAG_LAW if self.drag == AUTO_DRAG_LAW else self.drag],
            drag_coefficient_cd=self.drag_coefficient_cd,
            added_mass=self.added_mass,
            orientation=self.orientation,
            gravity_m_per_s2=self.gravity_m_per_s2,
            container=self.placement(),
            spring_mass_kg=self.spring_mass_kg,
        )


class FluidFields(StrictModel):
    """The fluid: a table id, or custom properties."""

    fluid: Identifier | None = Field(
        None,
        title="Fluid",
        description=f"Fluid id from `GET /fluids` (default `{bounds.DEFAULT_FLUID}`), "
        f"or `{CUSTOM_FLUID}` with viscosity_pa_s and density_kg_m3.",
    )
    viscosity_pa_s: float | None = quantity(
        None,
        ge=0.0,
        le=bounds.VISCOSITY_MAX_PA_S,
        validate_default=True,
        label="Viscosity",
        symbol="η",
        unit="Pa·s",
        description="Custom fluid dynamic viscosity eta [Pa s]; give it with density_kg_m3 instead of a fluid id.",
    )
    density_kg_m3: float | None = quantity(
        None,
        ge=0.0,
        le=bounds.DENSITY_MAX_KG_M3,
        validate_default=True,
        label="Density",
        symbol="ρ",
        unit="kg/m³",
        description="Custom fluid density rho_f [kg/m^3]; give it with viscosity_pa_s instead of a fluid id.",
    )
    temperature_c: float | None = temperature_field(
        "A table fluid's temperature [deg C]: its properties from its model (`GET /fluids/{id}?temperature_c=`), "
        "within the model's range; absent, the table's own temperature. Not for a custom fluid."
    )
    mass_fraction: float | None = mass_fraction_field(
        "A mixture's solute mass fraction (glycerol in glycerol_water, salt in seawater...), within its model's "
        "range (`GET /fluids`: mass_fraction_range); absent, the table's own. Only for a mixture."
    )

    @field_validator("temperature_c", "mass_fraction")
    @classmethod
    def _table_fluid_only(cls, value: float | None, info: ValidationInfo) -> float | None:
        custom = info.data.get("fluid") == CUSTOM_FLUID or info.data.get("viscosity_pa_s") is not None
        if value is not None and custom:
            raise ValueError(
                "a custom fluid's viscosity_pa_s and density_kg_m3 are its properties at its temperature and composition: "
                f"give {info.field_name} with a table fluid only"
            )
        return value

    @field_validator("viscosity_pa_s", "density_kg_m3")
    @classmethod
    def _custom_fluid(cls, value: float | None, info: ValidationInfo) -> float | None:
        fluid = info.data.get("fluid")
        if value is not None and fluid not in (None, CUSTOM_FLUID):
            raise ValueError(f"give either fluid={fluid} or custom viscosity_pa_s and density_kg_m3, not both")
        if value is None and fluid == CUSTOM_FLUID:
            raise ValueError(f"fluid={CUSTOM_FLUID} needs viscosity_pa_s and density_kg_m3")
        if info.field_name == "density_kg_m3" and "viscosity_pa_s" in info.data:
            viscosity_given = info.data["viscosity_pa_s"] is not None
            if viscosity_given and value is None:
                raise ValueError("a custom fluid needs density_kg_m3 as well as viscosity_pa_s")
            if value is not None and not viscosity_given:
                raise ValueError("a custom fluid needs viscosity_pa_s as well as density_kg_m3")
        return value

    @property
    def is_custom_fluid(self) -> bool:
        """Whether the fluid is given by its properties rather than a table id."""
        return self.viscosity_pa_s is not None


def split_commas(value: Any) -> Any:
    """``["rk4,rk45", "exact"]`` -> ``["rk4", "rk45", "exact"]`` (a query may separate list items by commas)."""
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return [part.strip() for v in value for part in v.split(",")]
    return value


def unique(value: list[Any], what: str) -> list[Any]:
    """``value`` if no item repeats; else a refusal naming the repeated ones."""
    repeated = sorted({str(m) for m in value if value.count(m) > 1})
    if repeated:
        raise ValueError(f"each {what} at most once; repeated: {', '.join(repeated)}")
    return value


class MethodList(StrictModel):
    """``methods`` as a list of names, each at most once (a query may also separate them by commas)."""

    @field_validator("methods", mode="before", check_fields=False)
    @classmethod
    def _split(cls, value: Any) -> Any:
        return split_commas(value)

    @field_validator("methods", check_fields=False)
    @classmethod
    def _once(cls, value: list[str]) -> list[str]:
        return unique(value, "method")


def duration_field() -> Any:
    """The simulated time span [s]."""
    return quantity(
        bounds.DEFAULT_DURATION_S,
        ge=bounds.DURATION_MIN_S,
        le=bounds.DURATION_MAX_S,
        label="Duration",
        symbol="T",
        unit="s",
        description="Simulated time [s].",
    )


class SimulationRequest(SphereFields, FluidFields, MethodList):
    """One run: the sphere, the spring, the fluid (a table id, or custom properties) and the numerics.

    The same fields are the JSON body of ``POST /simulate`` and the query of ``GET /simulate``.
    """

    model_config = ConfigDict(json_schema_extra={"examples": [SIMULATION_EXAMPLE]})

    duration_s: float = duration_field()
    time_step_s: float = quantity(
        bounds.DEFAULT_TIME_STEP_S,
        ge=bounds.TIME_STEP_MIN_S,
        le=bounds.TIME_STEP_MAX_S,
        label="Time step",
        symbol="h",
        unit="s",
        description="Step of the fixed-step methods, and the spacing of the output grid before thinning [s].",
    )
    methods: list[MethodName] = Field(
        default_factory=lambda: list(bounds.DEFAULT_METHODS),
        min_length=1,
        max_length=len(method_names()),
        json_schema_extra={"uniqueItems": True},
        title="Methods",
        description="Methods to run side by side, each at most once (in a query: repeated or comma-separated).",
    )
    rtol: float = quantity(
        bounds.DEFAULT_RTOL,
        ge=bounds.RTOL_MIN,
        le=bounds.RTOL_MAX,
        label="Relative tolerance",
        symbol="rtol",
        unit="1",
        description="Relative tolerance of the adaptive methods.",
    )
    atol: float = quantity(
        bounds.DEFAULT_ATOL,
        ge=bounds.ATOL_MIN,
        le=bounds.ATOL_MAX,
        label="Absolute tolerance",
        symbol="atol",
        unit="m, m/s",
        description="Absolute tolerance of the adaptive methods [m, m/s].",
    )
    max_points: int = quantity(
        bounds.DEFAULT_MAX_POINTS,
        ge=bounds.MAX_POINTS_MIN,
        le=bounds.MAX_POINTS_MAX,
        label="Output intervals",
        symbol="N",
        unit="count",
        description="Most intervals in the output grid: at most max_points + 1 samples, 0 and duration_s included.",
    )
    format: Literal["json", "csv", "arrow"] = Field(
        "json",
        description="`csv` returns the trajectories as CSV (as does `Accept: text/csv`); `arrow` as an Arrow IPC stream "
        "(as does `Accept: application/vnd.apache.arrow.stream`), the rest of the answer in its schema's metadata.",
    )
    energy_terms: bool = Field(
        False,
        title="Energy terms",
        description="Also return each method's kinetic and potential energy, the energy dissipated by drag along the true motion "
        "(E0 - E_true), its own energy error (E - E_true) beside its total `energy_j`, and the spring's and the drag's force.",
    )


class SimulationQuery(SimulationRequest):
    """``GET /simulate``'s query: :class:`SimulationRequest` read from strings (``mass_kg=0.5``, ``added_mass=true``)."""

    model_config = ConfigDict(strict=False)

    @field_validator("methods", mode="before")
    @classmethod
    def _one_string(cls, value: Any) -> Any:
        """``methods=rk4,exact`` read as one string (not through the framework's repeated parameters) is a list too."""
        return [value] if isinstance(value, str) else value


class ConvergenceRequest(SphereFields, FluidFields, MethodList):
    """A work-precision study: fixed-step methods over a ladder of steps, adaptive ones over a ladder of tolerances."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"fluid": bounds.EXAMPLE_FLUID, "methods": ["euler", "rk4", "rk45"], "duration_s": 5.0}]}
    )

    duration_s: float = duration_field()
    methods: list[IntegratorName] = Field(
        default_factory=lambda: list(bounds.DEFAULT_CONVERGENCE_METHODS),
        min_length=1,
        max_length=len(integrator_names()),
        json_schema_extra={"uniqueItems": True},
        description="Integrators to study, each at most once.",
    )
    time_steps_s: list[Annotated[float, Field(ge=bounds.TIME_STEP_MIN_S, le=bounds.TIME_STEP_MAX_S)]] | None = Field(
        None,
        min_length=bounds.LADDER_RUNGS_MIN,
        max_length=bounds.LADDER_RUNGS_MAX,
        json_schema_extra={"uniqueItems": True},
        description="Steps of the fixed-step ladder [s]; default: halvings from about 10 steps a period (`GET /catalogue`, studies).",
    )
    tolerances: list[Annotated[float, Field(ge=bounds.RTOL_MIN, le=bounds.RTOL_MAX)]] | None = Field(
        None,
        min_length=bounds.LADDER_RUNGS_MIN,
        max_length=bounds.LADDER_RUNGS_MAX,
        json_schema_extra={"uniqueItems": True},
        description="rtol values of the adaptive ladder (atol = rtol x 1e-3 x amplitude); default in `GET /catalogue` (studies).",
    )

    @field_validator("time_steps_s", "tolerances")
    @classmethod
    def _distinct(cls, value: list[float] | None) -> list[float] | None:
        return None if value is None else unique(value, "rung")


class CompareFluidsRequest(SphereFields):
    """The same sphere and spring in many fluids, for one duration."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"fluids": ["water", "glycerin", "blood", "honey"], "drag": "quadratic"}]})

    duration_s: float = duration_field()
    temperature_c: float | None = temperature_field(
        "A table fluid's temperature [deg C]: its properties from its model (`GET /fluids/{id}?temperature_c=`), "
        "a fluid outside its model's range gets a row of nulls with the reason; absent, each fluid's own temperature."
    )
    fluids: list[Identifier] | None = Field(
        None,
        min_length=1,
        max_length=MAX_FLUIDS_PER_COMPARISON,
        json_schema_extra={"uniqueItems": True},
        description="Fluid ids from `GET /fluids`, each at most once; default: every fluid.",
    )

    @field_validator("fluids", mode="before")
    @classmethod
    def _split(cls, value: Any) -> Any:
        return split_commas(value)

    @field_validator("fluids")
    @classmethod
    def _once(cls, value: list[str] | None) -> list[str] | None:
        return None if value is None else unique(value, "fluid")


class CriticalDampingRequest(SphereFields, FluidFields):
    """A sphere, a spring and a fluid whose density is kept; the viscosity is what the answer finds."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"mass_kg": 0.5, "radius_m": 0.05, "spring_constant_n_per_m": 10.0}]})


# --- Responses ---------------------------------------------------------------------------------


class Rung(BaseModel):
    """One rung of a ladder: its step or tolerance, the error it reached and what it cost."""

    time_step_s: float | None
    rtol: float | None
    max_abs_error_m: float | None = Field(description="Largest |x - x_true| over the ladder's sample times (null if diverged) [m].")
    final_abs_error_m: float | None
    steps: int
    rhs_evaluations: int
    wall_time_s: float
    diverged: bool


class ConvergenceResult(BaseModel):
    """A method's ladder, its theoretical order and, for a fixed-step method, the order fitted to the ladder."""

    kind: Literal["fixed_step", "adaptive"]
    order: int
    fitted_order: float | None = Field(
        description="Slope of log(error) against log(step) over the eight finest rungs in the asymptotic range "
        "(errors below 10 % of the amplitude and above ten times the reference's own error)."
    )
    rungs: list[Rung]


class ConvergenceResponse(BaseModel):
    """A work-precision diagram: error against right-hand-side evaluations for every method."""

    parameters: dict[str, Any]
    drag_law: DragLawName = Field(description="The law the study ran (drag=auto: the one its Reynolds number chose).")
    auto_drag_laws: list[DragLawName] | None = Field(
        None, description="drag=auto: the laws tried in turn, the last the one that ran; null when the request named its law."
    )
    error_reference: TruthName
    reference_error_m: float | None = Field(
        description="The reference's own error, bounded by its largest difference from a run ten times looser; null for a closed form."
    )
    amplitude_m: float
    results: dict[str, ConvergenceResult]


class FluidComparison(BaseModel):
    """One fluid's row of the comparison."""

    id: str
    name: str
    viscosity_pa_s: float | None = Field(description="At the row's temperature; null where the fluid's model does not reach it.")
    density_kg_m3: float | None
    temperature_c: float | None
    drag_coefficient_kg_per_s: float | None
    effective_damping_kg_per_s: float | None
    effective_mass_kg: float | None
    damping_ratio: float | None
    regime: Regime | None
    decay_time_s: float | None
    peak_speed_m_per_s: float | None
    max_reynolds_number: float | None
    valid_drag_law: DragLawName | None
    final_position_m: float | None
    final_velocity_m_per_s: float | None
    drag_law: DragLawName | None = Field(None, description="The law this fluid ran under (drag=auto may choose one per fluid).")
    unavailable: str | None = Field(None, description="Why the row is empty: the fluid's model does not reach temperature_c.")
    auto_drag_laws: list[DragLawName] | None = Field(
        None, description="drag=auto: the laws tried in turn, the last the one that ran; null when the request named its law."
    )


class CompareFluidsResponse(BaseModel):
    """Every requested fluid side by side."""

    parameters: dict[str, Any]
    fluids: list[FluidComparison]
    warnings: list[str]


class CustomFluid(BaseModel):
    """A fluid given by its properties in the request."""

    id: Literal["custom"] = "custom"
    name: str = "Custom fluid"
    viscosity_pa_s: float
    density_kg_m3: float


class ResolvedParameters(BaseModel):
    """The request as it was run: defaults filled in and the fluid looked up."""

    mass_kg: float
    radius_m: float
    spring_constant_n_per_m: float
    initial_position_m: float
    initial_velocity_m_per_s: float
    duration_s: float
    time_step_s: float
    fluid: Fluid | CustomFluid
    methods: list[str]
    rtol: float
    atol: float
    max_points: int
    spring_mass_kg: float
    drag: DragChoice = Field(description="As asked for (`auto` included); the law that ran is `system.drag_law`.")
    drag_coefficient_cd: float
    added_mass: bool
    orientation: Orientation
    gravity_m_per_s2: float
    container: ContainerName
    wall_distance_m: float | None
    container_radius_m: float | None
    energy_terms: bool


class ModelReference(BaseModel):
    """One law or model that produced the answer, with its reference."""

    role: str = Field(description="What it did: `drag_law`, `added_mass`, `spring_mass`, `container`, `truth`, `fluid_properties`.")
    name: str
    label: str
    reference: str


class SystemOut(BaseModel):
    """Derived quantities of the system; null where a quantity does not exist (no damping, no oscillation)."""

    drag_law: DragLawName
    auto_drag_laws: list[DragLawName] | None = Field(
        None, description="drag=auto: the laws tried in turn, the last the one that ran; null when the request named its law."
    )
    valid_drag_law: DragLawName | None = Field(description="The law the Reynolds number says holds here; null past the drag crisis.")
    error_reference: TruthName = Field(description="What the errors are measured against.")
    models: list[ModelReference] = Field(description="The laws and property models that produced this answer, with their references.")
    drag_coefficient_kg_per_s: float = Field(description="Steady Stokes coefficient c = 6 pi eta r [kg/s].")
    effective_damping_kg_per_s: float = Field(
        description="Damping of the chosen law; for a nonlinear law, the energy-equivalent linear damping at the initial amplitude."
    )
    effective_mass_kg: float
    added_mass_kg: float
    displaced_mass_kg: float
    oscillation_angular_frequency_rad_per_s: float | None = Field(
        description="Unsteady Stokes: w = Im s of the dominant pole pair of the Basset-Boussinesq-Oseen motion."
    )
    penetration_depth_m: float | None = Field(description="Unsteady Stokes: delta = sqrt(2 eta / (rho_f w)) at that w.")
    viscous_correction: float = Field(
        1.0, description="Factor K on the Stokes part of the drag from the wall or tank (1 in an unbounded fluid)."
    )
    container_gap_m: float | None = Field(
        None, description="Narrowest gap between the sphere and the wall or tank [m]; null when unbounded."
    )
    basset_coefficient_kg_per_sqrt_s: float | None = Field(
        None, description="Unsteady Stokes: beta = 6 r^2 sqrt(pi eta rho_f) of the history force beta int (dv/ds) / sqrt(t - s) ds."
    )
    natural_angular_frequency_rad_per_s: float
    natural_frequency_hz: float
    decay_rate_per_s: float = Field(
        description="gamma = c / (2 m_eff) [1/s] (unsteady Stokes: -Re s of the pole pair); not the damping ratio."
    )
    damping_ratio: float = Field(description="zeta = c / (2 sqrt(k m_eff)) (unsteady Stokes: -Re s / |s| of the pole pair); 1 is critical.")
    regime: Regime
    damped_angular_frequency_rad_per_s: float | None
    damped_frequency_hz: float | None = Field(description="wd / (2 pi) [Hz]; null when there is no oscillation.")
    damped_period_s: float | None
    quality_factor: float | None
    decay_time_s: float | None = Field(description="Amplitude e-folding time: 2 m_eff / c up to critical damping, 1/|slow root| above [s].")
    logarithmic_decrement: float | None
    stiffness_ratio: float
    sphere_volume_m3: float
    sphere_density_kg_m3: float
    equilibrium_position_m: float = Field(description="Rest position (m - rho_f V) g / k from the unloaded length; 0 when horizontal.")
    net_weight_n: float
    lighter_than_fluid: bool
    initial_energy_j: float
    final_energy_j: float = Field(description="Mechanical energy of the truth (exact or reference) at duration_s [J].")
    energy_dissipated_j: float
    peak_speed_m_per_s: float
    min_reynolds_number: float | None
    max_reynolds_number: float | None = Field(description="rho_f |v|max 2r / eta; null for an inviscid fluid.")


class FinalState(BaseModel):
    """The state at duration_s from the full-resolution run."""

    t_s: float
    x_m: float | None
    v_m_per_s: float | None


class MethodResult(BaseModel):
    """One method's trajectory (null after a divergence) and its cost.

    On the shared grid ``t_s``, except a fixed-step method whose steps are coarser than that grid: it is
    given at its own steps, listed in its own ``t_s`` (every k-th time of the shared grid).
    """

    kind: Literal["fixed_step", "adaptive", "closed_form", "reference"]
    t_s: list[float] | None = Field(
        None, description="Fixed-step methods coarser than the shared grid: the times of their own steps [s]; absent otherwise."
    )
    x_m: list[float | None]
    v_m_per_s: list[float | None]
    energy_j: list[float | None] = Field(description="Mechanical energy m_eff v^2/2 + k (x - x_eq)^2/2 on the grid [J].")
    kinetic_energy_j: list[float | None] | None = Field(None, description="With energy_terms: m_eff v^2 / 2 [J].")
    potential_energy_j: list[float | None] | None = Field(None, description="With energy_terms: k (x - x_eq)^2 / 2 [J].")
    dissipated_energy_j: list[float | None] | None = Field(
        None, description="With energy_terms: the work done by drag along the true motion, E0 - E_true [J]."
    )
    energy_error_j: list[float | None] | None = Field(
        None, description="With energy_terms: the method's energy error E - E_true [J]; kinetic + potential + dissipated - error = E0."
    )
    spring_force_n: list[float | None] | None = Field(
        None, description="With energy_terms: the spring's force with gravity and buoyancy, -k (x - x_eq) [N]."
    )
    drag_force_n: list[float | None] | None = Field(
        None, description="With energy_terms: the drag force on the sphere, -F_drag(v) (for the unsteady law, its steady part) [N]."
    )
    final: FinalState
    steps: int | None
    rhs_evaluations: int
    diverged: bool
    diverged_at_step: int | None
    diverged_at_t_s: float | None
    max_abs_error_m: float | None = Field(description="Largest |x - x_exact| over the method's own samples [m].")
    final_abs_error_m: float | None = Field(description="|x - x_exact| at duration_s [m].")
    largest_stable_time_step_s: float | None = Field(
        None, description="Fixed-step methods: the largest stable step up to time_step_s; null if none is."
    )


class SimulationResponse(BaseModel):
    """A run: what was asked, what the system is, every method's answer and what to beware of."""

    parameters: ResolvedParameters
    system: SystemOut
    t_s: list[float]
    results: dict[str, MethodResult]
    warnings: list[str]


class CriticalDampingPreset(BaseModel):
    """The custom fluid that critically damps the sphere under Stokes drag, as request fields to apply."""

    viscosity_pa_s: float = Field(description="eta = 2 sqrt(k m_eff) / (6 pi r) [Pa s].")
    density_kg_m3: float
    damping_ratio: float = Field(description="The damping ratio these fields give (1 within rounding).")
    fields: dict[str, Any] = Field(description="The request fields that select this case: the custom fluid and Stokes drag.")


class FluidNotFound(BaseModel):
    """An unknown fluid id; `GET /fluids` lists the valid ones."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"detail": "unknown fluid id; the valid ids are listed at GET /fluids", "valid_ids": ["water"]}]}
    )

    detail: str
    valid_ids: list[str]


class Health(BaseModel):
    """Liveness: the service answers and its fluid table is loaded."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"status": "ok", "version": "0.2.0", "fluids": 32, "methods": ["rk4"]}]})

    status: Literal["ok"]
    version: str
    fluids: int
    methods: list[str]


class Readiness(BaseModel):
    """Readiness: whether the service has warmed up and is not shutting down."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"ready": True, "version": "0.2.0"}]})

    ready: bool
    version: str


REQUEST_MODELS: tuple[type[BaseModel], ...] = (SimulationRequest, ConvergenceRequest, CompareFluidsRequest, CriticalDampingRequest)
"""Every request model: their field bounds are what the error messages quote."""
