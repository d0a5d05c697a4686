"""/convergence and /compare-fluids: fitted orders, falling errors, and agreement with single runs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from app.model.fluids import load_fluid_table


def strict(response) -> dict:
    assert response.status_code == 200, response.text[:500]
    return json.loads(response.text, parse_constant=lambda token: pytest.fail(f"non-standard JSON {token}"))


@pytest.mark.parametrize("fluid", ["glycerin", "blood"])
def test_fitted_orders(client, fluid: str) -> None:
    body = strict(client.post("/convergence", json={"fluid": fluid, "methods": ["euler", "semi_implicit_euler", "rk4"]}))
    assert body["error_reference"] == "exact"
    expected = {"euler": 1.0, "semi_implicit_euler": 1.0, "rk4": 4.0}
    for name, order in expected.items():
        result = body["results"][name]
        assert result["order"] == order
        assert result["fitted_order"] == pytest.approx(order, abs=0.2)
        steps = [r["time_step_s"] for r in result["rungs"]]
        assert steps == sorted(steps, reverse=True)
        assert all(r["rhs_evaluations"] > 0 and r["wall_time_s"] >= 0 for r in result["rungs"])


@pytest.mark.parametrize("drag", ["stokes", "schiller_naumann"])
def test_adaptive_errors_fall_with_the_tolerance(client, drag: str) -> None:
    body = strict(client.post("/convergence", json={"fluid": "glycerin", "drag": drag, "methods": ["rk45", "dop853"], "duration_s": 5.0}))
    for name in ("rk45", "dop853"):
        rungs = body["results"][name]["rungs"]
        errors = [r["max_abs_error_m"] for r in rungs]
        work = [r["rhs_evaluations"] for r in rungs]
        assert errors[-1] < 1e-4 * errors[0]
        tolerances = [r["rtol"] for r in rungs]
        assert np.polyfit(np.log(tolerances), np.log(errors), 1)[0] > 0.5  # falls with the tolerance, up to noise
        assert work == sorted(work)


def test_convergence_on_a_nonlinear_law_uses_the_reference(client) -> None:
    body = strict(client.post("/convergence", json={"fluid": "water", "drag": "quadratic", "methods": ["semi_implicit_euler"]}))
    assert body["error_reference"] == "reference"
    assert body["results"]["semi_implicit_euler"]["fitted_order"] == pytest.approx(1.0, abs=0.2)


def test_convergence_ladder_is_bounded(client) -> None:
    response = client.post("/convergence", json={"time_steps_s": [1e-6, 2e-6], "duration_s": 1000.0, "methods": ["rk4"]})
    assert response.status_code == 422
    assert json.loads(response.text)["detail"][0]["loc"] == ["body", "time_steps_s"]


def test_compare_fluids_covers_every_fluid_by_default(client) -> None:
    body = strict(client.post("/compare-fluids", json={}))
    assert [row["id"] for row in body["fluids"]] == list(load_fluid_table())
    for row in body["fluids"]:
        assert row["damping_ratio"] >= 0
        assert row["final_position_m"] is not None


@pytest.mark.parametrize("drag", ["stokes", "quadratic", "schiller_naumann", "unsteady_stokes"])
@pytest.mark.parametrize("added_mass", [False, True])
def test_compare_fluids_agrees_with_single_runs(client, drag: str, added_mass: bool) -> None:
    fluids = ["water", "glycerin", "honey", "air"]
    body = strict(client.post("/compare-fluids", json={"fluids": fluids, "drag": drag, "added_mass": added_mass}))
    truth = "exact" if drag in ("stokes", "unsteady_stokes") else "reference"
    for row in body["fluids"]:
        single = strict(
            client.get("/simulate", params={"fluid": row["id"], "drag": drag, "added_mass": added_mass, "methods": truth, "max_points": 2})
        )
        assert row["final_position_m"] == pytest.approx(single["results"][truth]["final"]["x_m"], abs=1e-8)
        assert row["damping_ratio"] == pytest.approx(single["system"]["damping_ratio"], rel=1e-9)
        assert row["max_reynolds_number"] == pytest.approx(single["system"]["max_reynolds_number"], rel=1e-3)
        assert row["valid_drag_law"] == single["system"]["valid_drag_law"]
        assert row["regime"] == single["system"]["regime"]


def test_compare_fluids_refuses_unknown_or_repeated_fluids(client) -> None:
    for fluids in (["water", "lava"], ["water", "water"], []):
        assert client.post("/compare-fluids", json={"fluids": fluids}).status_code == 422
