"""Fluids at a temperature: CoolProp's correlations against independent values, the table's consistency, the API's ranges."""

from __future__ import annotations

import pytest

from app.model.fluids import load_fluid_table
from app.model.properties import (
    COOLPROP_DENSITY_UNCERTAINTY,
    COOLPROP_VISCOSITY_UNCERTAINTY,
    PROPERTY_CACHE_ENTRIES,
    property_cache_entries,
)

from conftest import InProcessClient

TABLE = load_fluid_table()
MODELLED = [fid for fid, fluid in TABLE.items() if fluid.model is not None]


def test_the_modelled_fluids_are_coolprops_own() -> None:
    assert set(MODELLED) == {
        "water", "water_37c", "ethanol", "methanol", "benzene", "n_heptane", "air", "nitrogen", "helium", "carbon_dioxide",
        "liquid_nitrogen", "seawater",
    }  # fmt: skip


@pytest.mark.parametrize("fluid_id", MODELLED)
def test_at_its_own_temperature_each_model_agrees_with_the_table(fluid_id: str) -> None:
    """The table's values (from the handbooks and papers its sources name) against the model, within the model's bound."""
    fluid = TABLE[fluid_id]
    at = fluid.at(fluid.temperature_c)
    assert at.viscosity_pa_s == pytest.approx(fluid.viscosity_pa_s, rel=COOLPROP_VISCOSITY_UNCERTAINTY)
    assert at.density_kg_m3 == pytest.approx(fluid.density_kg_m3, rel=COOLPROP_DENSITY_UNCERTAINTY)
    low, high = at.temperature_range_c  # type: ignore[misc]
    assert low <= fluid.temperature_c <= high


@pytest.mark.parametrize(
    ("fluid_id", "temperature_c", "viscosity_pa_s", "density_kg_m3"),
    [
        # water at 0.101325 MPa, as the CRC Handbook (97th ed., "Viscosity of Liquids" and "Properties of Water") tabulates
        ("water", 0.01, 1.792e-3, 999.84),
        ("water", 25.0, 0.8900e-3, 997.05),
        ("water", 80.0, 0.3545e-3, 971.8),
        # dry air at one atmosphere, 25 deg C (CRC Handbook, "Viscosity of Gases"; the ideal-gas density of dry air)
        ("air", 25.0, 1.849e-5, 1.1839),
    ],
)
def test_the_models_reproduce_published_values(fluid_id: str, temperature_c: float, viscosity_pa_s: float, density_kg_m3: float) -> None:
    at = TABLE[fluid_id].at(temperature_c)
    assert at.viscosity_pa_s == pytest.approx(viscosity_pa_s, rel=5e-3)  # the handbook's figures carry 3-4 digits
    assert at.density_kg_m3 == pytest.approx(density_kg_m3, rel=5e-4)


def test_ranges_follow_the_phase_at_one_atmosphere() -> None:
    water = TABLE["water"].at().temperature_range_c
    assert water == pytest.approx((0.01, 99.97), abs=0.01)  # triple point to boiling point
    nitrogen_gas, nitrogen_liquid = TABLE["nitrogen"].at().temperature_range_c, TABLE["liquid_nitrogen"].at().temperature_range_c
    assert nitrogen_liquid[1] == pytest.approx(-195.8, abs=0.01)
    assert nitrogen_gas[0] == pytest.approx(-195.8, abs=0.01)
    assert TABLE["carbon_dioxide"].at().temperature_range_c[0] == pytest.approx(-78.46, abs=0.01)  # sublimes at 1 atm
    assert TABLE["glycerin"].at().temperature_range_c == (20.0, 20.0)  # a fixed point until it has a model
    assert TABLE["seawater"].at().temperature_range_c == (0.0, 100.0)  # the fit's range, kept below boiling


def test_the_lookup_cache_is_bounded() -> None:
    water = TABLE["water"]
    for k in range(PROPERTY_CACHE_ENTRIES + 50):
        water.at(1.0 + k * 1e-3)
    assert property_cache_entries() <= PROPERTY_CACHE_ENTRIES


def test_a_run_uses_exactly_what_the_fluid_endpoint_returns(client: InProcessClient) -> None:
    fluid = client.get("/fluids/water?temperature_c=37").json()
    run = client.get("/simulate?fluid=water&temperature_c=37&max_points=3").json()
    assert run["parameters"]["fluid"] == fluid
    assert fluid["temperature_c"] == 37.0
    assert fluid["reference_temperature_c"] == 20.0
    assert fluid["viscosity_pa_s"] == pytest.approx(TABLE["water_37c"].viscosity_pa_s, rel=1e-3)  # the table's 37 deg C entry
    default = client.get("/simulate?fluid=water&max_points=3").json()["parameters"]["fluid"]
    assert default["viscosity_pa_s"] == TABLE["water"].viscosity_pa_s  # absent, today's values
    assert default["reference_temperature_c"] is None


@pytest.mark.parametrize(
    ("query", "words"),
    [
        ("fluid=water&temperature_c=120", "allowed 0.01 <= temperature_c <= 99.974"),
        ("fluid=glycerin&temperature_c=25", "a fixed point"),
        ("fluid=liquid_nitrogen&temperature_c=-150", "<= -195.79"),
        ("fluid=custom&viscosity_pa_s=1&density_kg_m3=1000&temperature_c=25", "table fluid only"),
    ],
)
def test_a_temperature_outside_the_model_is_a_422_naming_it(client: InProcessClient, query: str, words: str) -> None:
    response = client.get(f"/simulate?{query}")
    assert response.status_code == 422
    detail = response.json()["detail"][0]
    assert detail["loc"][-1] == "temperature_c"
    assert words in detail["msg"]


def test_the_comparison_at_a_temperature_leaves_out_of_range_fluids_empty(client: InProcessClient) -> None:
    rows = client.post("/compare-fluids", json={"temperature_c": 50, "fluids": ["water", "liquid_nitrogen", "air"]}).json()["fluids"]
    by_id = {row["id"]: row for row in rows}
    assert [row["id"] for row in rows] == ["water", "liquid_nitrogen", "air"]
    assert by_id["water"]["viscosity_pa_s"] == pytest.approx(TABLE["water"].at(50.0).viscosity_pa_s)
    assert by_id["water"]["temperature_c"] == 50.0
    assert by_id["liquid_nitrogen"]["damping_ratio"] is None
    assert "liquid at one atmosphere" in by_id["liquid_nitrogen"]["unavailable"]
    assert by_id["air"]["unavailable"] is None


def test_the_fluid_list_states_each_model_and_its_range(client: InProcessClient) -> None:
    listed = {fluid["id"]: fluid for fluid in client.get("/fluids").json()}
    assert listed["water"]["model"] | {} == {"kind": "coolprop", "coolprop_name": "Water", "phase": "liquid"} | dict.fromkeys(
        ("mass_fraction", "max_temperature_c", "reference")
    )
    assert listed["seawater"]["model"]["mass_fraction"] == 0.035
    assert "Huber-JPCRD-2009" in listed["water"]["model_source"]
    assert listed["honey"]["model"] is None
    assert listed["honey"]["temperature_range_c"] == [listed["honey"]["temperature_c"]] * 2
