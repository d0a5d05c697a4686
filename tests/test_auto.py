"""drag=auto: the law the Reynolds number of its own motion says holds, self-consistently."""

from __future__ import annotations

import pytest

from app.model.drag import DRAG_LAWS
from app.model.sphere import SphereOnSpring
from app.simulation.auto import nearest_law, resolve_drag_law

from conftest import InProcessClient


@pytest.mark.parametrize("fluid", ["water", "glycerin", "honey", "air", "mercury", "castor_oil"])
def test_the_chosen_law_holds_at_the_reynolds_number_of_its_own_run(client: InProcessClient, fluid: str) -> None:
    out = client.get(f"/simulate?drag=auto&fluid={fluid}&max_points=11").json()
    system = out["system"]
    assert system["auto_drag_laws"][-1] == system["drag_law"]
    assert system["valid_drag_law"] == system["drag_law"]  # the full run's Re agrees with the choice
    assert out["warnings"][0].startswith(f"drag=auto chose {system['drag_law']}")
    truth = "exact" if DRAG_LAWS[system["drag_law"]].has_exact_solution else "reference"
    assert truth in out["results"]  # the chosen law's own truth stands in for the one asked for
    assert out["parameters"]["drag"] == "auto"


def test_a_named_law_is_left_alone(client: InProcessClient) -> None:
    system = client.get("/simulate?fluid=water&max_points=11").json()["system"]
    assert system["drag_law"] == "stokes"
    assert system["auto_drag_laws"] is None


def test_slow_creeping_motion_keeps_stokes_and_a_large_sphere_in_a_viscous_fluid_takes_the_history_force() -> None:
    creeping = SphereOnSpring(1e-4, 0.002, 0.01, 6.9, 1420.0, 0.001)
    assert resolve_drag_law(creeping, 10.0).system.drag_law.name == "stokes"
    # a light, large sphere in a very viscous oil: Re below 1 and the sphere large against the penetration depth
    heavy_fluid = SphereOnSpring(0.5, 0.05, 10.0, 50.0, 1000.0, 0.01)
    choice = resolve_drag_law(heavy_fluid, 10.0)
    assert choice.system.drag_law.name == "unsteady_stokes"
    assert choice.tried == ("stokes", "unsteady_stokes")
    assert choice.settled


def test_past_the_drag_crisis_the_newton_regime_laws_are_nearest() -> None:
    assert nearest_law(1e7).name in ("quadratic", "schiller_naumann")
    assert nearest_law(1e-3).name == "unsteady_stokes" or nearest_law(1e-3).reynolds_range[0] == 0.0


def test_studies_report_the_chosen_law(client: InProcessClient) -> None:
    study = client.post("/convergence", json={"drag": "auto", "fluid": "glycerin"}).json()
    assert study["drag_law"] == study["auto_drag_laws"][-1] == "schiller_naumann"
    assert study["error_reference"] == "reference"
    rows = client.post("/compare-fluids", json={"drag": "auto", "fluids": ["water", "honey", "mercury"]}).json()["fluids"]
    assert all(row["drag_law"] == row["valid_drag_law"] for row in rows)
    assert all(row["auto_drag_laws"][-1] == row["drag_law"] for row in rows)
