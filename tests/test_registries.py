"""Registries are the single source: a law or a method registered here appears everywhere with no other edit."""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from app import solver
from app.integrators import methods as integrators
from app.integrators.tableau import ButcherTableau
from app.model.drag import DRAG_LAWS, DragLaw, register, unregister
from app.model.sphere import SphereOnSpring
from app.simulation.methods import method_names

from conftest import build_app, client_for

CUBIC_COEFFICIENT = 0.8  # b of F = b v^3 [N s^3/m^3]: strong enough to matter at 0.45 m/s


def cubic_acceleration(t, x, v, p):  # noqa: ARG001
    """``a = -(k/m) x - (b/m) v^3 + g_net``."""
    return -p[0] * x - p[2] * v * v * v + p[1]


class CubicDrag(DragLaw):
    """A toy law, ``F = b v^3``, registered only by these tests."""

    name = "toy_cubic"
    label = "Toy cubic"
    prose = "toy cubic drag"
    formula = "F = b v^3"
    description = "A law that exists only in the test suite."
    reference = "the test suite"
    linear = False
    reynolds_range = (0.0, math.inf)
    priority = 99
    dynamics = solver.Dynamics("toy_cubic", cubic_acceleration)
    cost_per_evaluation_ns = 1.0

    def drag_parameters(self, system: SphereOnSpring) -> tuple[float, ...]:
        return (CUBIC_COEFFICIENT / system.effective_mass_kg,)

    def force_n(self, system: SphereOnSpring, v: np.ndarray) -> np.ndarray:  # noqa: ARG002
        return CUBIC_COEFFICIENT * np.asarray(v) ** 3


# Heun's method (the explicit trapezoidal rule), order 2.
HEUN = ButcherTableau(
    "toy_heun",
    2,
    c=(Fraction(0), Fraction(1)),
    a=((Fraction(0), Fraction(0)), (Fraction(1), Fraction(0))),
    b=(Fraction(1, 2), Fraction(1, 2)),
    label="Heun",
    description="The explicit trapezoidal rule, registered only by these tests.",
)


@pytest.fixture
def toy_law() -> Iterator[DragLaw]:
    law = register(CubicDrag())
    yield law
    unregister(law.name)


@pytest.fixture
def toy_method() -> Iterator[ButcherTableau]:
    integrators.register(HEUN)
    yield HEUN
    integrators.unregister(HEUN.name)


def _query_enum(openapi: dict, name: str) -> list[str]:
    parameter = next(p for p in openapi["paths"]["/simulate"]["get"]["parameters"] if p["name"] == name)
    schema = parameter["schema"]
    return schema.get("enum") or schema["items"]["enum"]


def test_a_registered_law_is_in_the_schema_the_page_and_a_run(toy_law: DragLaw) -> None:
    app = build_app()
    for client in client_for(app):
        openapi = client.get("/openapi.json").json()
        assert toy_law.name in openapi["components"]["schemas"]["SimulationRequest"]["properties"]["drag"]["enum"]
        assert toy_law.name in _query_enum(openapi, "drag")
        catalogue = client.get("/catalogue").json()
        assert toy_law.name in [law["name"] for law in catalogue["drag_laws"]]
        assert toy_law.name in catalogue["fields"]["drag"]["choices"]
        page = client.get("/").text
        assert 'value="toy_cubic"' in page  # a choice of the form's drag field
        body = client.get("/simulate", params={"drag": toy_law.name, "methods": "rk4,reference", "time_step_s": 0.001}).json()
    assert body["system"]["drag_law"] == toy_law.name
    assert any(model["reference"] == "the test suite" for model in body["system"]["models"])

    # the compiled kernel ran the toy's own force: SciPy on m x'' = -k x - b v^3 agrees
    def rhs(_: float, y: np.ndarray) -> np.ndarray:
        return np.array([y[1], (-10.0 * y[0] - CUBIC_COEFFICIENT * y[1] ** 3) / 0.5])

    truth = solve_ivp(rhs, (0.0, 10.0), [0.1, 0.0], method="DOP853", rtol=1e-12, atol=1e-15)
    assert body["results"]["rk4"]["final"]["x_m"] == pytest.approx(truth.y[0, -1], abs=1e-9)
    assert body["results"]["reference"]["final"]["x_m"] == pytest.approx(truth.y[0, -1], abs=1e-10)
    # and nowhere near the undamped motion, which a wrong kernel would give
    assert abs(body["results"]["rk4"]["final"]["x_m"] - 0.1 * math.cos(math.sqrt(20.0) * 10.0)) > 1e-3


def test_a_registered_method_is_in_the_schema_the_page_and_a_run(toy_method: ButcherTableau) -> None:
    assert toy_method.name in method_names()
    app = build_app()
    for client in client_for(app):
        assert toy_method.name in _query_enum(client.get("/openapi.json").json(), "methods")
        catalogue = client.get("/catalogue").json()
        entry = next(m for m in catalogue["methods"] if m["name"] == toy_method.name)
        assert (entry["kind"], entry["order"], entry["label"]) == ("fixed_step", 2, "Heun")
        errors = []
        for h in (0.01, 0.005):
            body = client.get("/simulate", params={"fluid": "glycerin", "methods": f"{toy_method.name},exact", "time_step_s": h}).json()
            errors.append(body["results"][toy_method.name]["max_abs_error_m"])
    assert math.log2(errors[0] / errors[1]) == pytest.approx(2.0, abs=0.1)  # the observed order is Heun's


@pytest.mark.usefixtures("toy_law")
def test_registering_a_name_twice_is_refused() -> None:
    with pytest.raises(ValueError, match="registered already"):
        register(CubicDrag())
    with pytest.raises(ValueError, match="registered already"):
        integrators.register(solver.RK4)


def test_every_law_and_method_is_in_the_catalogue_and_the_schema(client) -> None:
    catalogue = client.get("/catalogue").json()
    openapi = client.get("/openapi.json").json()
    assert [law["name"] for law in catalogue["drag_laws"]] == [*DRAG_LAWS, "auto"] == _query_enum(openapi, "drag")
    assert [m["name"] for m in catalogue["methods"]] == list(method_names()) == _query_enum(openapi, "methods")
    for law in catalogue["drag_laws"]:
        assert all(law[key] for key in ("reference", "formula", "label"))
    for method in catalogue["methods"]:
        assert re.fullmatch(r"#[0-9a-f]{6}", method["colour"])
    assert len({m["colour"] for m in catalogue["methods"]}) == len(catalogue["methods"])


def test_one_law_is_named_in_at_most_two_files_of_the_app() -> None:
    """The registry is the one place a law lives: its module and the tuple that registers it."""
    from pathlib import Path

    app = Path(__file__).resolve().parents[1] / "app"
    naming = [
        path.relative_to(app)
        for path in app.rglob("*")
        if path.suffix in {".py", ".js", ".html", ".css"} and "schiller" in path.read_text(encoding="utf-8").lower()
    ]
    assert len(naming) <= 2, naming


def test_a_viscous_correction_multiplies_the_viscous_drag_of_every_law() -> None:
    """The hook wall and container corrections use: a factor on the Stokes part, nothing else."""
    import dataclasses

    from app.model.containers import CONTAINERS, Placement

    base = SphereOnSpring(0.5, 0.05, 10.0, 1.412, 1261.0, 0.1)
    wall = Placement(CONTAINERS["wall"], 0.0844287)  # h = 1.69 r: K = 1.50
    assert wall.correction(0.05) == pytest.approx(1.5, rel=2e-3)
    for name in ("stokes", "schiller_naumann", "quadratic"):
        free = dataclasses.replace(base, drag_law=DRAG_LAWS[name])
        walled = dataclasses.replace(free, container=wall)
        v = np.array([1e-6, 0.01])  # creeping flow: Stokes' part dominates where there is one
        ratio = walled.drag_force_n(v) / free.drag_force_n(v)
        expected = 1.0 if name == "quadratic" else wall.correction(0.05)
        assert ratio == pytest.approx([expected, expected], rel=1e-3), name
