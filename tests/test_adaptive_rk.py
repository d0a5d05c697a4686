"""The compiled RK45 and DOP853 against SciPy's, the oracle: same steps, same answers."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.integrate import DOP853, RK45, solve_ivp

from app import solver
from app.integrators.embedded import DORMAND_PRINCE_54, DORMAND_PRINCE_853
from app.model.drag import DRAG_LAWS as LAWS
from app.model.sphere import SphereOnSpring

SCIPY = {"rk45": RK45, "dop853": DOP853}
# (viscosity, density): light, moderate, near-critical and heavy damping of the default sphere
FLUIDS = {"water": (1.0016e-3, 998.21), "glycerin": (1.412, 1261.0), "critical": (4.7463, 1261.0), "honey": (20.0, 1420.0)}
TOLERANCES = (1e-3, 1e-6, 1e-10)


def scipy_run(name: str, system: SphereOnSpring, t_end: float, t_eval: np.ndarray, rtol: float, atol: float, x0: float = 0.1):
    p = system.acceleration_parameters
    calls = 0

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        nonlocal calls
        calls += 1
        return np.array([y[1], system.dynamics.compiled(t, y[0], y[1], p)])

    y0 = [x0, system.initial_velocity_m_per_s]
    sol = solve_ivp(fun, (0.0, t_end), y0, method=SCIPY[name].__name__, rtol=rtol, atol=atol, t_eval=t_eval)
    stepper = SCIPY[name](fun, 0.0, np.array(y0), t_end, rtol=rtol, atol=atol)
    before = calls
    accepted = 0
    while stepper.status == "running":
        stepper.step()
        accepted += 1
    per_attempt = {"rk45": 6, "dop853": 12}[name]
    attempts = (calls - before) // per_attempt  # the two evaluations that choose the first step came before
    return sol, accepted, attempts - accepted


def _ulp_runs(name: str, system: SphereOnSpring, t_end: float, t_eval: np.ndarray, rtol: float, atol: float, most: int) -> list:
    """SciPy's runs with x0 = 0.1 or rtol moved by 1 to ``most`` ulps either way."""
    runs = []
    for ulps in range(1, most + 1):
        for direction in (1.0, 0.0):
            x0, r = 0.1, rtol
            for _ in range(ulps):
                x0, r = np.nextafter(x0, direction), np.nextafter(r, direction)
            runs.append(scipy_run(name, system, t_end, t_eval, rtol, atol, x0=x0))
            runs.append(scipy_run(name, system, t_end, t_eval, r, atol))
    return runs


def _counts_within_scipys_spread(ours, runs: list) -> None:
    """Our step counts within the spread of SciPy's over its ulp-perturbed runs (which must actually spread)."""
    spreads = {
        "accepted": (ours.steps, [a for _, a, _ in runs]),
        "rejected": (ours.rejected_steps, [r for _, _, r in runs]),
        "evaluations": (ours.rhs_evaluations, [sol.nfev for sol, _, _ in runs]),
    }
    assert any(max(theirs) > min(theirs) for _, theirs in spreads.values()), f"SciPy is steady here, yet we differ: {spreads}"
    for what, (ours_count, theirs) in spreads.items():
        width = max(max(theirs) - min(theirs), 1) + 0.01 * max(theirs)
        assert min(theirs) - width <= ours_count <= max(theirs) + width, (what, ours_count, theirs)


def test_tableaus_are_scipys() -> None:
    np.testing.assert_array_equal(DORMAND_PRINCE_54.a[:, :5], RK45.A)
    np.testing.assert_array_equal(DORMAND_PRINCE_54.b, RK45.B)
    np.testing.assert_array_equal(DORMAND_PRINCE_54.c, RK45.C)
    np.testing.assert_array_equal(DORMAND_PRINCE_54.e, RK45.E)
    np.testing.assert_array_equal(DORMAND_PRINCE_54.dense, RK45.P)
    np.testing.assert_array_equal(DORMAND_PRINCE_853.a, DOP853.A)
    np.testing.assert_array_equal(DORMAND_PRINCE_853.e, DOP853.E5)


CASES = list(itertools.product(["rk45", "dop853"], [n for n, law in LAWS.items() if not law.has_memory], FLUIDS, TOLERANCES))


@pytest.mark.slow
@pytest.mark.parametrize(("name", "law", "fluid", "rtol"), CASES, ids=["-".join(map(str, c)) for c in CASES])
def test_same_steps_and_answers_as_scipy(name: str, law: str, fluid: str, rtol: float) -> None:
    system = SphereOnSpring(0.5, 0.05, 10.0, *FLUIDS[fluid], 0.1, 0.05, drag_law=LAWS[law])
    t_end = 10.0
    t_eval = np.linspace(0.0, t_end, 101)
    atol = rtol * 1e-3
    ours = solver.METHODS[name].integrate(  # type: ignore[union-attr]
        system.dynamics, system.acceleration_parameters, 0.1, 0.05, t_end, t_eval, rtol, atol, 10**8
    )
    sol, accepted, rejected = scipy_run(name, system, t_end, t_eval, rtol, atol)
    scale = np.max(np.abs(sol.y[0]))
    difference = np.max(np.abs(ours.x - sol.y[0]))
    roundoff = 1e3 * np.finfo(float).eps * scale
    promised = 10 * (rtol * scale + atol)  # what the tolerance promises about the answer
    same = (ours.steps, ours.rejected_steps) == (accepted, rejected)
    if same:
        assert ours.rhs_evaluations == sol.nfev
        if difference > 1e-3 * rtol * scale + roundoff:
            # The same steps, yet apart by more than rounding: only where SciPy itself moves as far when x0 or
            # rtol moves by an ulp (its linear algebra's summation order differs between CPUs and BLAS builds).
            own = max(np.max(np.abs(run.y[0] - sol.y[0])) for run, _, _ in _ulp_runs(name, system, t_end, t_eval, rtol, atol, 1))
            assert difference <= 2 * own, f"{difference:.3g} apart with the same steps; SciPy moves {own:.3g} for an ulp"
    close = ours.steps == pytest.approx(accepted, rel=0.01, abs=1) and ours.rejected_steps == pytest.approx(rejected, rel=0.01, abs=1)
    if close and difference <= promised:
        return
    runs = [(sol, accepted, rejected), *_ulp_runs(name, system, t_end, t_eval, rtol, atol, 2)]
    if close:
        # Farther apart than the tolerance promises: only where SciPy itself moves about as far for an ulp
        # (heavy damping rides the stability boundary, where the global error outgrows the local tolerance).
        own = max(np.max(np.abs(run.y[0] - sol.y[0])) for run, _, _ in runs[1:] if run.y.shape == sol.y.shape)
        assert difference <= promised + 2 * own, f"{difference:.3g} apart; SciPy moves {own:.3g} for an ulp"
    else:
        _counts_within_scipys_spread(ours, runs)
    # Where the step size rides the stability boundary (heavy damping at tight tolerances), or where the
    # drag has no second derivative at v = 0 (|v| v, v |v|^0.687), accepting or rejecting a step turns on
    # the last bit: SciPy itself changes its step count when x0 or rtol moves by an ulp or two. Only there
    # (SciPy's own counts must actually spread) the compiled loop may differ, and by no more than that spread.
    # As accurate as SciPy: against a far tighter solution, our error is within SciPy's own (over its ulp-perturbed runs).
    tight = solve_ivp(
        lambda t, y: np.array([y[1], system.dynamics.compiled(t, y[0], y[1], system.acceleration_parameters)]),
        (0.0, t_end),
        [0.1, 0.05],
        method="DOP853",
        rtol=1e-13,
        atol=1e-16 * scale,
        t_eval=t_eval,
    )
    theirs_error = max(np.max(np.abs(run.y[0] - tight.y[0])) for run, _, _ in runs if run.y.shape == tight.y.shape)
    assert np.max(np.abs(ours.x - tight.y[0])) <= 3.0 * theirs_error + roundoff
