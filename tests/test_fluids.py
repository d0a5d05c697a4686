"""The fluid table: complete, physical, sourced, right at its stated temperatures, and loud when broken."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from app.model.fluids import DEFAULT_FLUIDS_PATH, FluidTableError, load_fluid_table

TABLE = load_fluid_table()

REQUIRED = [
    "water",
    "seawater",
    "glycerin",
    "blood",
    "honey",
    "olive_oil",
    "castor_oil",
    "sae_10w_motor_oil",
    "sae_30_motor_oil",
    "sae_40_motor_oil",
    "mercury",
    "ethanol",
    "methanol",
    "acetone",
    "benzene",
    "gasoline",
    "kerosene",
    "milk_whole",
    "air",
    "helium",
    "carbon_dioxide",
    "corn_syrup",
    "ethylene_glycol",
    "propylene_glycol",
    "sulfuric_acid_98",
    "acetic_acid_glacial",
    "liquid_nitrogen",
    "silicone_oil_pdms_100cst",
]

# Handbook values at 20 C and 1 atm: water (IAPWS-2008 viscosity, IAPWS-95 density), glycerol
# (Segur and Oberstar 1951; CRC Handbook), dry air (Lemmon et al. 2004 via the NIST WebBook).
HANDBOOK_20C = {
    "water": (1.0016e-3, 998.21),
    "glycerin": (1.412, 1261.0),
    "air": (1.8205e-5, 1.2041),
}


def test_every_required_fluid_is_there() -> None:
    table = TABLE
    assert len(table) >= 28
    missing = [fid for fid in REQUIRED if fid not in table]
    assert not missing


@pytest.mark.parametrize("fluid", list(TABLE.values()), ids=list(TABLE))
def test_entry_is_physical_and_sourced(fluid) -> None:
    assert 1e-6 < fluid.viscosity_pa_s < 1e3
    assert 0.05 < fluid.density_kg_m3 < 2e4
    assert -273.15 < fluid.temperature_c < 400
    citable = r"(1[89]|20)\d\d|Standard Reference Database \d+|technical data sheet"
    assert re.search(citable, fluid.source), "a source names its year, a reference database or a data sheet"
    assert len(fluid.source) > 20
    if fluid.density_kg_m3 < 10:  # gases
        assert "atm" in fluid.notes.lower() or "101.325" in fluid.notes or "101.325" in fluid.source


@pytest.mark.parametrize("fluid_id", HANDBOOK_20C)
def test_reference_values_within_two_percent_at_twenty_degrees(fluid_id: str) -> None:
    fluid = TABLE[fluid_id]
    viscosity, density = HANDBOOK_20C[fluid_id]
    assert fluid.temperature_c == 20.0
    assert fluid.viscosity_pa_s == pytest.approx(viscosity, rel=0.02)
    assert fluid.density_kg_m3 == pytest.approx(density, rel=0.02)


def test_glycerin_is_not_its_25_degree_value() -> None:
    assert TABLE["glycerin"].viscosity_pa_s > 1.2  # 0.93 Pa s would be the 25 C value


def _write(tmp_path: Path, content: object) -> Path:
    path = tmp_path / "fluids.json"
    path.write_text(content if isinstance(content, str) else json.dumps(content))
    return path


def _entries() -> list[dict]:
    return json.loads(DEFAULT_FLUIDS_PATH.read_text())["fluids"]


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{not json", "not valid JSON"),
        ({"fluids": _entries()[:5]}, "at least 28"),
        ({"fluids": [*_entries(), _entries()[0]]}, "duplicate fluid id"),
        ({"fluids": [{**_entries()[0], "viscosity_pa_s": -1.0}, *_entries()[1:]]}, "fluids.0.viscosity_pa_s"),
        ({"fluids": [{k: v for k, v in _entries()[0].items() if k != "source"}, *_entries()[1:]]}, "fluids.0.source"),
    ],
)
def test_a_broken_table_fails_loudly(tmp_path: Path, content: object, message: str) -> None:
    with pytest.raises(FluidTableError, match=re.escape(message)):
        load_fluid_table(_write(tmp_path, content))


def test_a_missing_table_fails_loudly(tmp_path: Path) -> None:
    with pytest.raises(FluidTableError, match="not found"):
        load_fluid_table(tmp_path / "absent.json")


def _nested(depth: int) -> str:
    return '{"fluids": ' + "[" * depth + "]" * depth + "}"


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda path: path.mkdir(), "is a directory"),
        (lambda path: path.write_bytes(b'{"fluids": "\xff\xfe"}'), "not UTF-8"),
        (lambda path: path.write_text(_nested(100_000)), "nested too deeply"),
        (
            lambda path: path.write_text(json.dumps({"fluids": [{**_entries()[0], "viscosity_pa_s": 1e308}, *_entries()[1:]]})),
            "viscosity_pa_s",
        ),
    ],
    ids=["directory", "not-utf8", "deeply-nested", "huge-value"],
)
def test_an_unreadable_table_is_one_line(tmp_path: Path, make, message: str) -> None:
    path = tmp_path / "fluids.json"
    make(path)
    with pytest.raises(FluidTableError, match=message) as caught:
        load_fluid_table(path)
    assert "\n" not in str(caught.value)


def test_the_service_needs_its_default_and_example_fluids(tmp_path: Path) -> None:
    without_water = [entry for entry in _entries() if entry["id"] != "water"]
    with pytest.raises(FluidTableError, match="lacks water"):
        load_fluid_table(_write(tmp_path, {"fluids": without_water}), required=("water", "glycerin"))
