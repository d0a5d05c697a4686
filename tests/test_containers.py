"""Walls and tanks: the drag factors against published values, and what the API does with them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.model.containers import CONTACT_GAP_FRACTION, CONTAINERS, WALL_CONTACT_SWITCH, Placement
from app.model.drag import DRAG_LAWS
from app.model.sphere import SphereOnSpring

from conftest import InProcessClient

WALL, TANK = CONTAINERS["wall"], CONTAINERS["cylinder"]
# O'Neill's exact solution for a non-rotating sphere translating parallel to a plane wall, as tabulated by
# Goldman, Cox and Brenner (1967): h/r and the drag factor K
ONEILL = [(10.0677, 1.0591), (3.7622, 1.1671), (2.3524, 1.3079), (1.5431, 1.5675), (1.1276, 2.1255), (1.0453, 2.6475), (1.005004, 3.7863)]


@pytest.mark.parametrize(("h", "exact"), ONEILL)
def test_the_wall_factor_follows_oneills_exact_solution(h: float, exact: float) -> None:
    tolerance = 0.01 if h > 2.0 else 0.06
    assert WALL.correction(1.0, h) == pytest.approx(exact, rel=tolerance)


def test_the_wall_factor_is_continuous_where_faxen_meets_goldman_cox_brenner() -> None:
    at = 1.0 + WALL_CONTACT_SWITCH
    below, above = WALL.correction(1.0, at * (1 - 1e-12)), WALL.correction(1.0, at * (1 + 1e-12))
    assert below == pytest.approx(above, rel=1e-9)
    h = np.geomspace(1.0001, 1000.0, 2000)
    k = np.array([WALL.correction(1.0, x) for x in h])
    assert np.all(np.diff(k) < 0)  # farther is weaker
    assert k[-1] == pytest.approx(1.0 / (1.0 - 9.0 / 16.0 / 1000.0), rel=1e-9)


def test_the_tank_factor_tends_to_faxens_centreline_law() -> None:
    for lam in (1e-3, 1e-2):
        assert TANK.correction(lam, 1.0) == pytest.approx(1.0 + 2.1050 * lam, rel=2 * lam * lam * 10)
    lam = np.linspace(0.01, 0.9, 90)
    k = np.array([TANK.correction(x, 1.0) for x in lam])
    assert np.all(np.diff(k) > 0)


def test_stokes_damping_grows_by_the_factor_and_the_response_says_so(client: InProcessClient) -> None:
    base = "/simulate?fluid=glycerin&methods=rk4,exact&max_points=11&radius_m=0.02"
    free = client.get(base).json()["system"]
    walled = client.get(base + "&container=wall&wall_distance_m=0.03").json()
    k = WALL.correction(0.02, 0.03)
    assert walled["system"]["viscous_correction"] == pytest.approx(k, rel=1e-12)
    assert walled["system"]["damping_ratio"] == pytest.approx(k * free["damping_ratio"], rel=1e-12)
    assert walled["system"]["container_gap_m"] == pytest.approx(0.01)
    assert any(m["role"] == "container" and "Faxen" in m["reference"] for m in walled["system"]["models"])
    assert free["viscous_correction"] == 1.0
    assert free["container_gap_m"] is None
    tank = client.get(base + "&container=cylinder&container_radius_m=0.05").json()["system"]
    assert tank["viscous_correction"] == pytest.approx(TANK.correction(0.02, 0.05), rel=1e-12)


@pytest.mark.parametrize(
    ("query", "field", "words"),
    [
        ("container=wall", "wall_distance_m", "container=wall needs wall_distance_m"),
        ("container_radius_m=0.2", "container_radius_m", "size of container=cylinder"),
        ("container=cylinder&container_radius_m=0.04", "container_radius_m", "must exceed radius_m = 0.05 m"),
        ("container=wall&wall_distance_m=1000", "wall_distance_m", "100"),
        ("container=box", "container", "unknown container"),
    ],
)
def test_a_bad_container_is_a_422_naming_the_field(client: InProcessClient, query: str, field: str, words: str) -> None:
    response = client.get(f"/simulate?{query}")
    assert response.status_code == 422
    detail = response.json()["detail"][0]
    assert detail["loc"][-1] == field
    assert words in detail["msg"]


def test_warnings_near_contact_and_outside_creeping_flow(client: InProcessClient) -> None:
    near = client.get("/simulate?fluid=honey&radius_m=0.02&methods=exact&container=wall&wall_distance_m=0.0205").json()
    assert any("unreliable" in w and f"under {CONTACT_GAP_FRACTION:g} of the radius" in w for w in near["warnings"])
    fast = client.get("/simulate?fluid=water&methods=exact&container=cylinder&container_radius_m=0.2").json()
    assert any("creeping-flow result" in w for w in fast["warnings"])
    full = client.get("/simulate?fluid=honey&radius_m=0.02&methods=exact&container=cylinder&container_radius_m=0.024").json()
    assert any("fills more than" in w for w in full["warnings"])


def test_the_history_law_takes_the_wall_on_its_stokes_part() -> None:
    free = SphereOnSpring(0.5, 0.05, 10.0, 1.412, 1261.0, 0.1, drag_law=DRAG_LAWS["unsteady_stokes"])
    walled = SphereOnSpring(0.5, 0.05, 10.0, 1.412, 1261.0, 0.1, drag_law=DRAG_LAWS["unsteady_stokes"], container=Placement(WALL, 0.08))
    k = WALL.correction(0.05, 0.08)
    assert walled.drag_state.model.damping_kg_per_s == pytest.approx(k * 6 * math.pi * 1.412 * 0.05, rel=1e-12)
    assert walled.drag_state.model.history_kg_per_sqrt_s == free.drag_state.model.history_kg_per_sqrt_s
