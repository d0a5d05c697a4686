"""The fluid table: Newtonian fluids at one temperature each, with their sources (``app/fluids.json``).

Loaded and validated by :func:`load_fluid_table` when the service is built, never at import.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from app.model.properties import CoolPropModel, IncompressibleModel, TemperatureRangeError

DEFAULT_FLUIDS_PATH = Path(__file__).resolve().parents[1] / "fluids.json"
MIN_FLUIDS = 28  # the paper's table had about 28 fluids; fewer means the file is damaged
FLUID_VISCOSITY_MAX_PA_S = 1e6  # soft bitumen; beyond this a "fluid" does not flow on a spring's time scale
FLUID_DENSITY_MAX_KG_M3 = 25_000.0  # above osmium (22 590 kg/m3), the densest element
TEMPERATURE_MAX_C = 5000.0  # far above any liquid's boiling point at one atmosphere
MAX_TABLE_BYTES = 4 * 1024 * 1024  # the table is about 20 KB; a file this large is not one


class PropertyModelSpec(BaseModel):
    """How a table fluid's properties follow temperature: a CoolProp fluid in one phase at one atmosphere."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: Literal["coolprop", "coolprop_incompressible"]
    coolprop_name: str = Field(pattern=r"^[A-Za-z0-9-]+$", description="CoolProp's name of the fluid, e.g. `Water`.")
    phase: Literal["liquid", "gas"] = Field(description="The phase the table's fluid is in at one atmosphere.")
    mass_fraction: float | None = Field(None, ge=0.0, le=1.0, description="A solution's solute mass fraction [kg/kg].")
    max_temperature_c: float | None = Field(None, description="Where the table stops an incompressible fit (below boiling).")
    reference: str | None = Field(None, description="The data an incompressible fit comes from.")

    def model(self) -> CoolPropModel | IncompressibleModel:
        """The evaluator of this model."""
        if self.kind == "coolprop_incompressible":
            if self.mass_fraction is None or self.max_temperature_c is None or self.reference is None:
                raise ValueError(f"{self.coolprop_name}: an incompressible model needs mass_fraction, max_temperature_c and reference")
            return IncompressibleModel(self.coolprop_name, self.mass_fraction, self.max_temperature_c, self.reference)
        return CoolPropModel(self.coolprop_name, self.phase)


class Fluid(BaseModel):
    """A Newtonian-fluid approximation at one temperature, with where the numbers come from."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        allow_inf_nan=False,
        json_schema_extra={
            "examples": [
                {
                    "id": "glycerin",
                    "name": "Glycerin (glycerol, anhydrous)",
                    "viscosity_pa_s": 1.412,
                    "density_kg_m3": 1261.0,
                    "temperature_c": 20.0,
                    "source": "J. B. Segur and H. E. Oberstar, Ind. Eng. Chem. 43, 2117-2120 (1951)",
                    "notes": "Strongly temperature dependent: about 1.41 Pa s at 20 C but about 0.93 Pa s at 25 C.",
                }
            ]
        },
    )

    id: str = Field(pattern=r"^[a-z0-9_]+$", description="Slug used in requests, e.g. `glycerin`.")
    name: str = Field(min_length=1)
    viscosity_pa_s: float = Field(gt=0.0, le=FLUID_VISCOSITY_MAX_PA_S, description="Dynamic viscosity at `temperature_c` [Pa s].")
    density_kg_m3: float = Field(gt=0.0, le=FLUID_DENSITY_MAX_KG_M3, description="Density at `temperature_c` (gases at 1 atm) [kg/m^3].")
    temperature_c: float = Field(ge=-273.15, le=TEMPERATURE_MAX_C, description="Temperature both values belong to [deg C].")
    source: str = Field(min_length=10, description="Citable reference for the values.")
    notes: str = Field(description="Caveats: non-Newtonian, temperature dependence, grade.")
    model: PropertyModelSpec | None = Field(
        None, description="How the properties follow temperature (`GET /fluids/{id}?temperature_c=`); null: a fixed point."
    )
    reference_temperature_c: float | None = Field(
        None, description="The table's own temperature, when `temperature_c` is another (properties from the model)."
    )
    temperature_range_c: tuple[float, float] | None = Field(
        None, description="The temperatures the model covers [deg C] (its phase at one atmosphere); a fixed point: its own."
    )
    model_source: str | None = Field(None, description="Where the model's properties come from; null for a fixed point.")

    def at(self, temperature_c: float | None = None) -> Fluid:
        """This fluid described with its model's range and source, its properties at ``temperature_c`` (None: the table's).

        Raises :class:`~app.model.properties.TemperatureRangeError` outside the model's range (a fixed point: any
        temperature but its own).
        """
        if self.model is None:
            here = self.temperature_c
            described = self.model_copy(update={"temperature_range_c": (here, here)})
            if temperature_c is None or temperature_c == here:
                return described
            raise TemperatureRangeError(self.id, here, here, "a fixed point: the table has no temperature model for it yet")
        model = self.model.model()
        described = self.model_copy(update={"temperature_range_c": model.range_c, "model_source": model.source})
        if temperature_c is None:
            return described
        try:
            eta, rho = model.properties(temperature_c)
        except TemperatureRangeError as exc:
            raise TemperatureRangeError(self.id, exc.low_c, exc.high_c, exc.why) from exc
        return described.model_copy(
            update={
                "viscosity_pa_s": eta,
                "density_kg_m3": rho,
                "temperature_c": temperature_c,
                "reference_temperature_c": self.temperature_c,
            }
        )


class FluidTable(BaseModel):
    """The whole file: ``{"fluids": [...]}`` with unique ids."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    fluids: tuple[Fluid, ...] = Field(min_length=MIN_FLUIDS)

    @field_validator("fluids")
    @classmethod
    def _unique_ids(cls, fluids: tuple[Fluid, ...]) -> tuple[Fluid, ...]:
        seen: set[str] = set()
        for fluid in fluids:
            if fluid.id in seen:
                raise ValueError(f"duplicate fluid id {fluid.id!r}")
            seen.add(fluid.id)
        return fluids


class FluidTableError(RuntimeError):
    """``fluids.json`` is missing or invalid; the message is one line saying what and where."""


def load_fluid_table(path: Path = DEFAULT_FLUIDS_PATH, required: Iterable[str] = ()) -> dict[str, Fluid]:
    """Read and validate the table; fluids keyed by id in file order. Every id in ``required`` must be there.

    Any problem raises :class:`FluidTableError` with one line saying what and where.
    """
    try:
        if path.stat().st_size > MAX_TABLE_BYTES:
            raise FluidTableError(f"fluid table {path} is over {MAX_TABLE_BYTES} bytes")
        text = path.read_text(encoding="utf-8")
        table = FluidTable.model_validate(json.loads(text))
    except FileNotFoundError as exc:
        raise FluidTableError(f"fluid table not found: {path}") from exc
    except IsADirectoryError as exc:
        raise FluidTableError(f"fluid table {path} is a directory, not a file") from exc
    except OSError as exc:
        raise FluidTableError(f"fluid table {path} cannot be read: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        raise FluidTableError(f"fluid table {path} is not UTF-8 text (byte {exc.start})") from exc
    except RecursionError as exc:
        raise FluidTableError(f"fluid table {path} is nested too deeply to be a fluid table") from exc
    except json.JSONDecodeError as exc:
        raise FluidTableError(f"fluid table {path} is not valid JSON: {exc}") from exc
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise FluidTableError(f"fluid table {path} is invalid at {where}: {first['msg']} ({exc.error_count()} errors)") from exc
    fluids = {fluid.id: fluid for fluid in table.fluids}
    missing = [fid for fid in required if fid not in fluids]
    if missing:
        raise FluidTableError(f"fluid table {path} lacks {', '.join(missing)}, which the service needs")
    return fluids
