"""The page in a real browser: Playwright for Python driving Chromium against the service on a free port.

Every page is served with a strict Content-Security-Policy added to every response, and every test
fails on a console error, an uncaught exception or a CSP violation.
"""

from __future__ import annotations

import datetime
import itertools
import json
import math
import re
from pathlib import Path
from typing import Any

import httpx
import pytest
from pages import PHONE, format_number

# Records when each key went down on an element (page time, ms), to tell a burst from keys with pauses between them.
KEY_TIMES_JS = """
(selector) => {
  window.__keyTimes = [];
  document.querySelector(selector).addEventListener('keydown', () => window.__keyTimes.push(performance.now()));
}
"""


def _api(server: str, params: dict[str, Any] | str) -> dict[str, Any]:
    response = httpx.get(f"{server}/simulate", params=params, timeout=30)
    assert response.status_code == 200, response.text
    return response.json()


def _catalogue(server: str) -> dict[str, Any]:
    response = httpx.get(f"{server}/catalogue", timeout=30)
    assert response.status_code == 200, response.text
    return response.json()


def _assert_nothing_inline(server: str, page: Any) -> None:
    """No inline style, script or handler in the served markup; in the live DOM, styles only as CSSOM custom properties."""
    html = httpx.get(f"{server}/", timeout=30).text
    assert not re.search(r"\sstyle=|<style|\son[a-z]+=", html)
    # The scripts without a src are the catalogue and the messages, JSON data blocks (not executable, so the CSP allows them).
    assert not re.search(r"<script(?![^>]*\b(?:src=|type=\"application/json\"))", html)
    assert len(re.findall(r"<script\b", html)) == 3
    styled = page.evaluate(
        """() => [...document.querySelectorAll('[style]')].flatMap((el) => [...el.style]).filter((p) => !p.startsWith('--'))"""
    )
    assert styled == [], "the scripts set only custom properties (colours) through the CSSOM"
    assert not re.search(r"<style|\son[a-z]+=", page.content())


def _boxes(page: Any) -> dict[str, dict[str, str]]:
    """The text of every final-position box, by method."""
    return page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll('#finals .final-box')].map((box) => [
            box.dataset.method,
            Object.fromEntries([...box.querySelectorAll('[data-field]')].map((el) => [el.dataset.field, el.textContent])),
        ]))"""
    )


def _box_values(page: Any) -> dict[str, dict[str, str]]:
    return page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll('#finals .final-box')].map((box) => [
            box.dataset.method,
            Object.fromEntries([...box.querySelectorAll('[data-field]')].map((el) => [el.dataset.field, el.dataset.value])),
        ]))"""
    )


# ---------------------------------------------------------------- tests


@pytest.mark.browser
def test_fluid_list_has_every_fluid_and_custom(open_page, server):
    w = open_page()
    w.wait_run(1)
    fluids = httpx.get(f"{server}/fluids", timeout=10).json()
    options = w.page.eval_on_selector_all("#fluid option", "els => els.map((o) => [o.value, o.textContent])")
    assert [value for value, _ in options] == [f["id"] for f in fluids] + ["custom"]
    for (_, text), fluid in zip(options, fluids, strict=False):
        assert fluid["name"] in text
        assert "Pa·s" in text
        assert "kg/m³" in text
        assert "°C" in text
    # Custom reveals the viscosity and density fields.
    from playwright.sync_api import expect

    expect(w.page.locator("#viscosity_pa_s")).to_be_hidden()
    w.page.select_option("#fluid", "custom")
    expect(w.page.locator("#viscosity_pa_s")).to_be_visible()
    expect(w.page.locator("#density_kg_m3")).to_be_visible()
    assert float(w.page.input_value("#viscosity_pa_s")) == fluids[0]["viscosity_pa_s"]


@pytest.mark.browser
def test_glycerin_run_shows_the_final_positions_the_api_returns(open_page, server):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    w.page.select_option("#fluid", "glycerin")
    w.page.click("#run")
    w.wait_run(2)
    expect(w.page.locator("#results")).to_have_attribute("data-fluid", "glycerin")
    assert "fluid=glycerin" in w.page.evaluate("location.search")

    expected = _api(server, {"fluid": "glycerin"})  # every other field at its API default
    shown = _boxes(w.page)
    values = _box_values(w.page)
    assert list(shown) == list(expected["results"])
    for name, result in expected["results"].items():
        final = result["final"]
        assert shown[name]["final-x"] == format_number(w.page, final["x_m"])
        assert shown[name]["final-v"] == format_number(w.page, final["v_m_per_s"])
        assert float(values[name]["final-x"]) == final["x_m"]
        assert float(values[name]["final-v"]) == final["v_m_per_s"]
        assert values[name]["rhs-evaluations"] == str(result["rhs_evaluations"])
        assert values[name]["steps"] == ("" if result["steps"] is None else str(result["steps"]))
    # The same numbers in the table view, and the summary of the system.
    table = w.page.eval_on_selector_all("#final-table tbody tr", "rows => rows.map((r) => [...r.children].map((c) => c.textContent))")
    assert [row[0] for row in table] == list(expected["results"])
    assert table[0][1] == format_number(w.page, expected["results"][table[0][0]]["final"]["x_m"])
    zeta = w.page.locator('#system [data-key="zeta"]')
    expect(zeta).to_contain_text(format_number(w.page, expected["system"]["damping_ratio"]))
    expect(zeta).to_contain_text("underdamped")
    expect(w.page.locator("#warning-list li")).to_have_count(len(expected["warnings"]))


@pytest.mark.browser
def test_play_advances_the_clock_and_moves_the_sphere(open_page):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    clock = page.locator("#clock")
    scene = page.locator("#scene")
    expect(clock).to_have_attribute("data-time", "0")
    expect(scene).to_have_attribute("data-sphere-px", re.compile(r"^\d"))
    start_px_text = scene.get_attribute("data-sphere-px")
    start_px = float(start_px_text)
    start_x = float(scene.get_attribute("data-sphere-x-m"))
    assert start_x == pytest.approx(0.1)  # the default initial position
    layers = scene.get_attribute("data-layers")

    page.click("#play")
    expect(page.locator("#play")).to_have_attribute("aria-pressed", "true")
    page.wait_for_function("() => Number(document.getElementById('clock').dataset.time) > 0.3")
    page.click("#play")  # pause
    expect(page.locator("#play")).to_have_text("Play")
    paused_at = float(clock.get_attribute("data-time"))
    assert paused_at > 0.3
    assert float(scene.get_attribute("data-sphere-px")) != start_px
    assert float(scene.get_attribute("data-sphere-x-m")) != start_x
    expect(clock).to_contain_text("t = ")
    assert scene.get_attribute("data-layers") == layers, "the static layer was repainted while playing"
    page.wait_for_timeout(150)
    assert float(clock.get_attribute("data-time")) == paused_at

    # Step goes to the next output sample (10 s / 1000 intervals = 0.01 s).
    page.click("#step")
    page.wait_for_function("(t) => Number(document.getElementById('clock').dataset.time) > t", arg=paused_at)
    stepped = float(clock.get_attribute("data-time"))
    assert 0 < stepped - paused_at <= 0.01 + 1e-9
    page.click("#step-back")  # and back again, to the sample before
    page.wait_for_function("(t) => Number(document.getElementById('clock').dataset.time) < t", arg=stepped)
    assert float(clock.get_attribute("data-time")) == pytest.approx(paused_at, abs=0.01)
    page.click("#restart")
    expect(clock).to_have_attribute("data-time", "0")
    expect(scene).to_have_attribute("data-sphere-px", start_px_text)

    # The speed control spans 0.1x to 10x real time.
    page.locator("#speed").fill("1")
    expect(page.locator("#speed-value")).to_have_text("10×")
    page.locator("#speed").fill("-1")
    expect(page.locator("#speed-value")).to_have_text("0.1×")


@pytest.mark.browser
def test_a_coarse_step_keeps_the_exact_sphere_smooth_and_playback_reaches_the_end(open_page, server):
    from playwright.sync_api import expect

    query = "methods=rk4,exact&time_step_s=0.5&max_points=200"
    w = open_page(f"/?{query}")
    w.wait_run(1)
    page = w.page
    answer = _api(server, query)
    t = answer["t_s"]
    assert len(t) == 201
    assert len(answer["results"]["rk4"]["t_s"]) == 21
    scene = page.locator("#scene")
    # Between two of rk4's steps the sphere on screen (the closed form's) is at the closed form's sample, not on a
    # straight line between steps.
    k = 5  # t = 0.25 s, half-way through the first step
    page.locator("#scrub").fill(str(t[k]))
    expect(page.locator("#clock")).to_have_attribute("data-time", str(t[k]))
    shown = float(scene.get_attribute("data-sphere-x-m"))
    exact = answer["results"]["exact"]["x_m"]
    assert shown == pytest.approx(exact[k], rel=1e-12, abs=1e-15)
    chord = (exact[0] + exact[10]) / 2
    assert abs(shown - chord) > 1e-3  # far from the chord of the first step: 0.25 s is a quarter period here
    # Played at ten times real time to its end, the time slider reaches the end.
    page.locator("#speed").fill("1")
    page.click("#play")
    expect(page.locator("#play")).to_have_text("Play", timeout=10_000)
    assert float(page.get_attribute("#clock", "data-time")) == answer["parameters"]["duration_s"]
    assert float(page.input_value("#scrub")) == answer["parameters"]["duration_s"]


@pytest.mark.browser
def test_bad_mass_is_shown_next_to_the_mass_field_and_keeps_the_results(open_page):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    before = _boxes(w.page)
    requests: list[str] = []
    w.page.on("request", lambda r: "/simulate" in r.url and requests.append(r.url))
    w.page.fill("#mass_kg", "-1")
    w.page.click("#run")
    error = w.page.locator("#mass_kg-error")
    expect(error).to_be_visible()
    expect(error).to_contain_text("mass_kg")
    expect(error).to_contain_text("1e-06 <= mass_kg <= 1000")
    expect(w.page.locator("#mass_kg")).to_have_attribute("aria-invalid", "true")
    expect(w.page.locator("#mass_kg")).to_be_focused()
    expect(w.page.locator("#status")).to_contain_text("previous run")
    assert requests == [], "an invalid form must not be sent"
    assert _boxes(w.page) == before
    # Correcting the field clears its error.
    w.page.fill("#mass_kg", "0.5")
    expect(error).to_be_hidden()


@pytest.mark.browser
def test_api_refusal_is_shown_next_to_its_field_and_keeps_the_results(open_page):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    before = _boxes(page)
    search = page.evaluate("location.search")
    # Within every field's range, but 1e10 fixed steps exceed the work limit: the API answers 422 on time_step_s.
    page.fill("#duration_s", "10000")
    page.fill("#time_step_s", "1e-6")
    for name in ("rk45", "exact"):
        page.uncheck(f"#method-{name}")
    with page.expect_response(lambda r: "/simulate" in r.url) as answer:
        page.click("#run")
    assert answer.value.status == 422
    w.expected_error("status of 422")  # Chromium logs every 4xx response; this one is the point of the test
    error = page.locator("#time_step_s-error")
    expect(error).to_be_visible()
    expect(error).to_contain_text("time_step_s")
    expect(error).to_contain_text("s of CPU")
    expect(page.locator("#status")).to_contain_text("previous run")
    expect(page.locator("#mass_kg-error")).to_be_hidden()
    assert _boxes(page) == before
    assert page.evaluate("location.search") == search
    expect(page.locator("#results")).to_have_attribute("data-run", "1")


@pytest.mark.browser
def test_share_link_reproduces_the_run_in_a_new_page(open_page):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    page.click('[data-preset="blood"]')
    w.wait_run(2)
    page.check("#method-euler")
    page.fill("#mass_kg", "0.7")
    page.fill("#initial_velocity_m_per_s", "-0.25")
    page.click("#run")
    w.wait_run(3)
    link = page.get_attribute("#permalink", "href")
    assert link == page.input_value("#share-url") == page.url
    assert "fluid=blood" in link
    assert "mass_kg=0.7" in link
    assert "methods=euler,rk4,rk45,exact" in link
    shown = _boxes(page)

    other = open_page(link, context=page.context)
    other.wait_run(1)
    expect(other.page.locator("#fluid")).to_have_value("blood")
    expect(other.page.locator("#mass_kg")).to_have_value("0.7")
    expect(other.page.locator("#method-euler")).to_be_checked()
    assert _boxes(other.page) == shown
    assert other.page.url == link


@pytest.mark.browser
def test_csv_and_json_downloads_of_the_current_run(open_page, server):
    w = open_page("/?methods=euler,rk4,exact&max_points=50")
    w.wait_run(1)
    page = w.page
    with page.expect_download() as csv_download:
        page.click("#download-csv")
    lines = Path(csv_download.value.path()).read_text().splitlines()
    assert lines[0].startswith("t_s,euler_x_m,euler_v_m_per_s,rk4_x_m,rk4_v_m_per_s,exact_x_m,exact_v_m_per_s,")
    assert "rk4_energy_j" in lines[0]
    assert "rk4_error_m" in lines[0]
    assert len(lines) == 1 + 51
    day = datetime.datetime.now(datetime.UTC).date().isoformat()
    assert csv_download.value.suggested_filename == f"viscospring-water-stokes-{day}.csv"  # named after the run and its day

    with page.expect_download() as json_download:
        page.click("#download-json")
    assert json_download.value.suggested_filename == f"viscospring-water-stokes-{day}.json"
    data = json.loads(Path(json_download.value.path()).read_text())
    # The answer on screen: the share link's query and the energy terms the page asks for besides.
    search = page.evaluate("location.search.slice(1)")
    assert "energy_terms" not in search
    expected = _api(server, f"{search}&energy_terms=true")
    assert data == expected
    assert "kinetic_energy_j" in data["results"]["euler"]
    assert list(data["results"]) == ["euler", "rk4", "exact"]


@pytest.mark.browser
def test_critically_damped_preset_sets_zeta_to_one(open_page):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    page.fill("#mass_kg", "0.8")
    page.fill("#radius_m", "0.03")
    with page.expect_response("**/critical-damping") as answer:
        page.click('[data-preset="critical"]')
    w.wait_run(2)
    # The service computes the preset from the form's sphere and fluid, sent as strictly typed JSON.
    sent = answer.value.request.post_data_json
    assert sent["mass_kg"] == 0.8
    assert sent["radius_m"] == 0.03
    assert sent["spring_constant_n_per_m"] == 10
    assert sent["added_mass"] is False
    assert sent["fluid"] == "water"
    assert "gravity_m_per_s2" not in sent  # hidden: horizontal
    preset = answer.value.json()
    assert preset["damping_ratio"] == pytest.approx(1)
    expect(page.locator("#fluid")).to_have_value("custom")
    expect(page.locator("#viscosity_pa_s")).to_be_visible()
    eta = float(page.input_value("#viscosity_pa_s"))
    assert eta == preset["fields"]["viscosity_pa_s"]
    assert eta == pytest.approx(2 * math.sqrt(10.0 * 0.8) / (6 * math.pi * 0.03), rel=1e-12)
    assert float(page.input_value("#density_kg_m3")) == pytest.approx(998.21)  # water's, the fluid before
    zeta = page.locator('#system [data-key="zeta"]')
    expect(zeta).to_contain_text("critically damped")
    expect(zeta).to_contain_text("1")
    assert "fluid=custom" in page.url
    assert "viscosity_pa_s=" in page.url


@pytest.mark.browser
def test_every_method_and_every_plot_run_without_errors_under_the_csp(open_page, server):
    from playwright.sync_api import expect

    w = open_page("/?fluid=glycerin&methods=euler,semi_implicit_euler,rk4,rk45,dop853,radau,bdf,lsoda,exact&time_step_s=0.5")
    w.wait_run(1)
    page = w.page
    expect(page.locator("#finals .final-box")).to_have_count(9)
    expect(page.locator("#energy-method")).to_have_value("euler")
    page.select_option("#energy-method", "exact")
    expect(page.locator('[data-legend="energy"] li')).to_have_count(5)
    for plot in ("#plot-x", "#plot-err", "#plot-e", "#plot-phase"):
        assert int(page.get_attribute(plot, "data-layers") or 0) >= 1
    # Euler diverges at this step in glycerin: the box says where, a warning says why.
    expect(page.locator('[data-method="euler"] [data-field="diverged"]')).to_contain_text(re.compile(r"Diverged at step \d"))
    expect(page.locator("#warnings")).to_be_visible()
    expect(page.locator("#warnings")).to_have_attribute("role", "status")  # polite: re-announced warnings do not interrupt
    expect(page.locator("#warning-list li", has_text="euler diverged at step 17")).to_have_count(1)
    expect(page.locator('[data-method="euler"] [data-field="diverged"]')).to_contain_text("Diverged at step 17")
    page.click("#play")
    page.wait_for_function("() => Number(document.getElementById('clock').dataset.time) > 0.2")
    page.click("#play")
    _assert_nothing_inline(server, page)


@pytest.mark.browser
def test_the_csp_probe_catches_a_violation(open_page):
    w = open_page()
    w.wait_run(1)
    w.page.evaluate("document.body.insertAdjacentHTML('beforeend', '<p style=\"color: red\">x</p>')")
    w.page.wait_for_function("() => window.__cspViolations.length > 0")
    assert "style-src" in w.violations()[0]
    # The browser reports the refused style on the console too; that one is expected here.
    w.expected_error("Content Security Policy")
    w.page.evaluate("window.__cspViolations.length = 0")


@pytest.mark.browser
def test_phone_width_fits_and_every_control_is_labelled_and_reachable(open_page):
    from playwright.sync_api import expect

    w = open_page(viewport=PHONE)
    w.wait_run(1)
    page = w.page
    assert page.evaluate("document.documentElement.scrollWidth") <= PHONE["width"]
    unlabelled = page.evaluate(
        """() => [...document.querySelectorAll('input, select, button, textarea')]
            .filter((el) => !el.closest('[hidden]'))
            .filter((el) => !(el.labels && el.labels.length) && !el.getAttribute('aria-label') && !el.textContent.trim())
            .map((el) => el.id || el.outerHTML)"""
    )
    assert unlabelled == []
    # The canvases fill their boxes at device resolution.
    size = page.evaluate("(() => { const c = document.getElementById('plot-x'); return [c.width, c.clientWidth]; })()")
    assert size[0] == round(size[1] * page.evaluate("devicePixelRatio"))
    assert size[1] <= PHONE["width"]
    # The keyboard reaches the form and the player; Enter in a field runs.
    page.focus("#mass_kg")
    page.keyboard.press("Tab")
    expect(page.locator("#mass_kg-unit")).to_be_focused()  # the mass's unit
    page.keyboard.press("Tab")
    expect(page.locator("#mass_kg-live")).to_be_focused()  # the mass's live slider
    page.keyboard.press("Tab")
    expect(page.locator("#radius_m")).to_be_focused()
    page.fill("#radius_m", "0.04")
    page.keyboard.press("Enter")
    w.wait_run(2)
    page.focus("#play")
    page.keyboard.press("Enter")
    expect(page.locator("#play")).to_have_attribute("aria-pressed", "true")
    page.keyboard.press("Space")
    expect(page.locator("#play")).to_have_attribute("aria-pressed", "false")


FRAME_INTERVALS_JS = """() => new Promise((resolve) => {
    const times = [];
    const tick = (t) => { times.push(t); if (times.length < 61) requestAnimationFrame(tick); else resolve(times); };
    requestAnimationFrame(tick);
})"""
# A frame of the 10,001-point answer may cost at most this much more than one of a 101-point answer played in the same
# browser just before (its static layers drawn once, its samples looked up, not scanned), plus a couple of ms for jitter.
FRAME_COST_RATIO = 2.0
FRAME_COST_SLACK_MS = 2.0
FRAME_INTERVAL_RATIO = 1.5  # and the frames come nearly as often
FRAME_INTERVAL_SLACK_MS = 8.0


def _play_frames(w: Any) -> tuple[float, float, dict[str, str | None]]:
    """Play for 60 animation frames: the scene's own mean cost of a frame, the median interval between frames, and the
    static layers' paint counts before playing."""
    page = w.page
    layers = {c: page.get_attribute(c, "data-layers") for c in ("#scene", "#plot-x", "#plot-e")}
    page.click("#play")
    intervals = page.evaluate(FRAME_INTERVALS_JS)
    page.click("#play")
    gaps = sorted(b - a for a, b in itertools.pairwise(intervals))
    return float(page.get_attribute("#scene", "data-frame-ms")), gaps[len(gaps) // 2], layers


@pytest.mark.browser
def test_animation_of_a_10001_point_response_is_cheap_per_frame(open_page):
    small = open_page("/?methods=euler,rk4,rk45,exact&max_points=100&time_step_s=0.1")
    small.wait_run(1)
    base_ms, base_interval, _ = _play_frames(small)
    small.page.close()
    w = open_page("/?methods=euler,rk4,rk45,exact&max_points=10000&time_step_s=0.001")
    w.wait_run(1)
    page = w.page
    assert page.evaluate("document.getElementById('scrub').max") == "10"
    frame_ms, median, layers = _play_frames(w)
    assert frame_ms <= FRAME_COST_RATIO * base_ms + FRAME_COST_SLACK_MS, f"a frame takes {frame_ms} ms to draw, {base_ms} ms for 101 points"
    assert median <= FRAME_INTERVAL_RATIO * base_interval + FRAME_INTERVAL_SLACK_MS, f"median frame interval {median:.1f} ms"
    for canvas, count in layers.items():
        assert page.get_attribute(canvas, "data-layers") == count, f"{canvas} repainted its static layer while playing"


@pytest.mark.browser
def test_drag_law_and_orientation_come_from_the_schema(open_page):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    # A nonlinear law has no closed form: the reference takes the exact solution's place.
    expect(page.locator("#drag_coefficient_cd")).to_be_hidden()
    page.select_option("#drag", "quadratic")
    expect(page.locator("#drag_coefficient_cd")).to_be_visible()
    expect(page.locator("#method-exact")).not_to_be_checked()
    expect(page.locator("#method-reference")).to_be_checked()
    page.select_option("#orientation", "vertical")
    expect(page.locator("#gravity_m_per_s2")).to_be_visible()
    # The presets of the page context fill the gravity field; the one in use is pressed.
    earth = page.locator('[data-gravity="9.80665"]')
    expect(earth).to_have_attribute("aria-pressed", "true")
    moon = page.locator(".gravity-presets button", has_text="Moon")
    moon.click()
    expect(page.locator("#gravity_m_per_s2")).to_have_value("1.62")
    expect(moon).to_have_attribute("aria-pressed", "true")
    expect(earth).to_have_attribute("aria-pressed", "false")
    page.fill("#gravity_m_per_s2", "24.79")
    expect(page.locator(".gravity-presets button", has_text="Jupiter")).to_have_attribute("aria-pressed", "true")
    page.locator(".gravity-presets button", has_text="Earth").click()
    page.click("#run")
    w.wait_run(2)
    assert "drag=quadratic" in page.url
    assert "orientation=vertical" in page.url
    expect(page.locator("#plot-err-title")).to_have_text("Error against the reference solution")
    expect(page.locator('#finals [data-method="reference"]')).to_contain_text("the truth")
    expect(page.locator(".scene-box")).to_have_class(re.compile(r"\bis-vertical\b"))
    expect(page.locator('#system [data-key="equilibrium"]')).to_be_visible()
    assert "gravity_m_per_s2=9.80665" in page.url


# ---------------------------------------------------------------- the studies


def _rows(page: Any, table: str, key: str) -> list[str]:
    """The `data-<key>` of every body row of a table, in the order shown."""
    return page.eval_on_selector_all(f"{table} tbody tr", f"rows => rows.map((r) => r.dataset.{key})")


@pytest.mark.browser
def test_work_precision_study_shows_the_orders_the_api_fits(open_page, server):
    from playwright.sync_api import expect

    w = open_page("/?methods=euler,rk4,rk45,exact")
    w.wait_run(1)
    page = w.page
    expect(page.locator("#accuracy-body")).to_be_hidden()
    with page.expect_request("**/convergence") as sent:
        page.click("#run-convergence")
    expect(page.locator("#accuracy")).to_have_attribute("data-run", "1")
    body = sent.value.post_data_json
    # The form's sphere, fluid and duration; only the integrators among the ticked methods.
    assert body["methods"] == ["euler", "rk4", "rk45"]
    assert body["fluid"] == "water"
    assert body["mass_kg"] == 0.5
    assert body["duration_s"] == 10
    assert "time_step_s" not in body
    assert "max_points" not in body

    plot = page.locator("#plot-wp")
    expect(plot).to_be_visible()
    expect(plot).to_have_attribute("data-methods", "euler,rk4,rk45")
    expect(plot).to_have_attribute("data-layers", "1")  # the static layer, drawn once
    expect(page.locator('[data-legend="work-precision"] li')).to_have_count(3)
    expect(page.locator("#accuracy-truth")).to_contain_text("exact (closed-form) solution")

    expected = httpx.post(f"{server}/convergence", json=body, timeout=30).json()
    assert expected["error_reference"] == "exact"
    assert page.get_attribute("#accuracy", "data-error-reference") == "exact"
    assert int(plot.get_attribute("data-points")) == sum(
        1 for r in expected["results"].values() for g in r["rungs"] if g["max_abs_error_m"] is not None
    )
    assert _rows(page, "#order-table", "method") == list(expected["results"])
    for name, result in expected["results"].items():
        row = page.locator(f'#order-table tr[data-method="{name}"]')
        fitted = row.locator('[data-field="fitted-order"]')
        order = result["fitted_order"]
        expect(fitted).to_have_text("—" if order is None else f"{order:.2f}")
        assert fitted.get_attribute("data-value") == ("" if order is None else str(order))
        expect(row.locator('[data-field="order"]')).to_have_text(str(result["order"]))
    assert expected["results"]["euler"]["fitted_order"] == pytest.approx(1, abs=0.2)
    assert expected["results"]["rk4"]["fitted_order"] == pytest.approx(4, abs=0.2)
    assert expected["results"]["rk45"]["fitted_order"] is None

    # Every rung of a method, with its step, error, evaluations and wall time in ms.
    page.click('#rungs details[data-method="rk4"] summary')
    cells = page.eval_on_selector_all(
        '#rungs details[data-method="rk4"] tbody tr', "rows => rows.map((r) => [...r.children].map((c) => c.dataset.value))"
    )
    rungs = expected["results"]["rk4"]["rungs"]
    assert [float(c[0]) for c in cells] == [r["time_step_s"] for r in rungs]
    assert [float(c[1]) for c in cells] == [r["max_abs_error_m"] for r in rungs]
    assert [int(c[4]) for c in cells] == [r["rhs_evaluations"] for r in rungs]
    assert all(float(c[5]) >= 0 for c in cells)
    expect(page.locator('#rungs details[data-method="rk45"] thead')).to_contain_text("rtol", use_inner_text=False)
    # The chart reads a rung by the keyboard: the first readable one is euler's first, as the service sent it.
    plot.focus()
    page.keyboard.press("ArrowRight")
    first = expected["results"]["euler"]["rungs"][0]
    readout = plot.get_attribute("data-readout")
    assert readout.startswith(f"euler, h = {format_number(page, first['time_step_s'], 3)} s: ")
    assert f"error {format_number(page, first['max_abs_error_m'], 3)} m" in readout
    expect(page.locator("#plot-wp-readout")).to_have_text(readout)

    # A ladder over the work limit (from a long duration) is refused by the API and marked on the duration.
    page.fill("#duration_s", "5000")
    with page.expect_response("**/convergence") as answer:
        page.click("#run-convergence")
    assert answer.value.status == 422
    w.expected_error("status of 422")
    expect(page.locator("#duration_s-error")).to_contain_text("s of CPU")
    expect(page.locator("#accuracy-status")).to_contain_text("previous study")
    page.fill("#duration_s", "10")
    expect(page.locator("#duration_s-error")).to_be_hidden()

    # A field the browser refuses is marked in the form and nothing is sent; the study on screen stays.
    posted: list[str] = []
    page.on("request", lambda r: "/convergence" in r.url and posted.append(r.url))
    page.fill("#mass_kg", "-1")
    page.click("#run-convergence")
    expect(page.locator("#mass_kg-error")).to_be_visible()
    expect(page.locator("#accuracy-status")).to_contain_text("mass_kg")
    assert posted == []
    expect(page.locator("#accuracy")).to_have_attribute("data-run", "1")
    expect(plot).to_have_attribute("data-layers", "1")


@pytest.mark.browser
def test_fluid_comparison_sorts_by_damping_ratio_and_picks_a_fluid(open_page, server):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    table = httpx.get(f"{server}/fluids", timeout=30).json()
    with page.expect_request("**/compare-fluids") as sent:
        page.click("#run-comparison")
    expect(page.locator("#comparison")).to_have_attribute("data-run", "1")
    body = sent.value.post_data_json
    assert "fluid" not in body
    assert "fluids" not in body  # every fluid
    assert body["duration_s"] == 10
    expected = httpx.post(f"{server}/compare-fluids", json=body, timeout=30).json()
    zeta = {f["id"]: f["damping_ratio"] for f in expected["fluids"]}

    # One row per fluid of /fluids, in the table's order; the bars in the same order.
    expect(page.locator("#fluid-table tbody tr")).to_have_count(len(table))
    assert _rows(page, "#fluid-table", "fluid") == [f["id"] for f in table]
    assert page.get_attribute("#plot-zeta", "data-order") == ",".join(f["id"] for f in table)
    assert int(page.get_attribute("#plot-zeta", "data-layers") or 0) >= 1
    expect(page.locator("#fluid-table th[aria-sort]")).to_have_count(0)
    shown = page.eval_on_selector_all(
        '#fluid-table tbody td[data-key="damping_ratio"]', "cells => cells.map((c) => Number(c.dataset.value))"
    )
    assert shown == [zeta[f["id"]] for f in table]

    # Sort by damping ratio with a click (ascending), then with the keyboard (descending).
    header = page.locator('#fluid-table thead th[data-key="damping_ratio"]')
    header.locator("button").click()
    expect(header).to_have_attribute("aria-sort", "ascending")
    ascending = sorted(zeta, key=zeta.__getitem__)
    assert _rows(page, "#fluid-table", "fluid") == ascending
    assert page.get_attribute("#plot-zeta", "data-order") == ",".join(ascending)
    header.locator("button").focus()
    page.keyboard.press("Enter")
    expect(header).to_have_attribute("aria-sort", "descending")
    assert _rows(page, "#fluid-table", "fluid") == ascending[::-1]
    expect(page.locator("#fluid-table th[aria-sort]")).to_have_count(1)
    # Another column takes the sort over.
    name = page.locator('#fluid-table thead th[data-key="name"]')
    name.locator("button").click()
    expect(name).to_have_attribute("aria-sort", "ascending")
    expect(header).not_to_have_attribute("aria-sort", re.compile("."))

    # A row click takes its fluid into the form and runs it; so does the fluid's name, a button.
    expect(page.locator('#fluid-table tr[data-fluid="water"]')).to_have_attribute("aria-current", "true")
    page.click('#fluid-table tr[data-fluid="glycerin"] td[data-key="regime"]')
    expect(page.locator("#fluid")).to_have_value("glycerin")
    expect(page.locator('#fluid-table tr[data-fluid="glycerin"]')).to_have_attribute("aria-current", "true")
    expect(page.locator('#fluid-table tr[data-fluid="water"]')).not_to_have_attribute("aria-current", "true")
    expect(page.locator("#plot-zeta")).to_have_attribute("data-selected", "glycerin")
    expect(page.locator("#comparison-status")).to_contain_text("Glycerin")
    page.locator('#fluid-table tr[data-fluid="honey"] button.use').focus()
    page.keyboard.press("Enter")
    expect(page.locator("#fluid")).to_have_value("honey")
    expect(page.locator(".fluid-summary")).to_contain_text("6.9 Pa·s")
    # A picked fluid runs at once (the glycerin run may be cancelled by the honey pick: no count is waited for).
    expect(page.locator("#results")).to_have_attribute("data-fluid", "honey")
    # Choosing a fluid in the form marks its row too.
    page.select_option("#fluid", "blood")
    expect(page.locator('#fluid-table tr[data-fluid="blood"]')).to_have_attribute("aria-current", "true")


@pytest.mark.browser
def test_studies_fit_a_phone_under_the_csp_with_every_control_labelled(open_page, server):
    from playwright.sync_api import expect

    w = open_page("/?fluid=glycerin&drag=quadratic&methods=euler,rk45,reference", viewport=PHONE)
    w.wait_run(1)
    page = w.page
    page.focus("#run-convergence")
    page.keyboard.press("Enter")
    page.focus("#run-comparison")
    page.keyboard.press("Space")
    expect(page.locator("#accuracy")).to_have_attribute("data-run", "1")
    expect(page.locator("#comparison")).to_have_attribute("data-run", "1")
    # Nonlinear drag: the errors are against the reference solution, and the study says so.
    expect(page.locator("#accuracy-truth")).to_contain_text("reference solution")
    expect(page.locator("#plot-wp")).to_have_attribute("data-methods", "euler,rk45")
    assert page.evaluate("document.documentElement.scrollWidth") <= PHONE["width"]
    for canvas in ("#plot-wp", "#plot-zeta"):
        size = page.evaluate(f"(() => {{ const c = document.querySelector('{canvas}'); return [c.width, c.clientWidth]; }})()")
        assert size[0] == round(size[1] * page.evaluate("devicePixelRatio"))
        assert size[1] <= PHONE["width"]
    unlabelled = page.evaluate(
        """() => [...document.querySelectorAll('#accuracy button, #comparison button, #accuracy summary, .gravity-presets button')]
            .filter((el) => !el.getAttribute('aria-label') && !el.textContent.trim())
            .map((el) => el.outerHTML)"""
    )
    assert unlabelled == []
    _assert_nothing_inline(server, page)


# ---------------------------------------------------------------- the catalogue


@pytest.mark.browser
def test_labels_colours_and_presets_come_from_the_catalogue(open_page, server):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    catalogue = _catalogue(server)
    # The page reads the same catalogue from its JSON data block.
    assert page.evaluate("JSON.parse(document.getElementById('catalogue').textContent)") == catalogue
    laws = {law["name"]: law for law in catalogue["drag_laws"]}
    options = page.eval_on_selector_all("#drag option", "els => els.map((o) => [o.value, o.textContent.trim()])")
    assert options == [[name, laws[name]["label"]] for name in catalogue["fields"]["drag"]["choices"]]
    orientations = page.eval_on_selector_all("#orientation option", "els => els.map((o) => [o.value, o.textContent.trim()])")
    assert orientations == [[o["name"], o["label"]] for o in catalogue["orientations"]]
    gravity = page.eval_on_selector_all(".gravity-presets button", "els => els.map((b) => [b.dataset.gravity, b.textContent])")
    assert [float(g) for g, _ in gravity] == [p["gravity_m_per_s2"] for p in catalogue["gravity_presets"]]
    assert all(text.startswith(p["label"]) for (_, text), p in zip(gravity, catalogue["gravity_presets"], strict=True))
    presets = page.eval_on_selector_all("[data-preset]", "els => els.map((b) => [b.dataset.preset, b.textContent])")
    assert presets == [[p["name"], p["label"]] for p in catalogue["presets"]]
    # Every field's label, symbol and unit, and its bounds.
    for name in ("mass_kg", "spring_constant_n_per_m", "time_step_s", "rtol"):
        spec = catalogue["fields"][name]
        label = page.locator(f'label[for="{name}"]')
        expect(label).to_contain_text(spec["label"])
        expect(label).to_contain_text(f"[{spec['unit']}]")
        expect(label.locator("var")).to_have_text(spec["symbol"])
        assert page.get_attribute(f"#{name}", "data-minimum") == str(spec["minimum"])
    # The energy terms are the page's own request, not a field of the form.
    expect(page.locator("#energy_terms")).to_have_count(0)
    # Method colours and kind labels, on the form's list and the result boxes.
    methods = {m["name"]: m for m in catalogue["methods"]}
    swatches = page.eval_on_selector_all(
        ".method-list [data-swatch]", "els => els.map((s) => [s.dataset.swatch, getComputedStyle(s).getPropertyValue('--swatch').trim()])"
    )
    assert swatches == [[m["name"], m["colour"]] for m in catalogue["methods"]]
    for name in ("rk4", "rk45", "exact"):
        expect(page.locator(f'#finals [data-method="{name}"] .badge')).to_have_text(methods[name]["kind_label"])
        expect(page.locator(f'label[for="method-{name}"] .badge')).to_contain_text(methods[name]["kind_label"])
    colour = page.evaluate("getComputedStyle(document.querySelector('#finals [data-method=\"rk45\"] .swatch')).backgroundColor")
    hexed = "#" + "".join(f"{int(c):02x}" for c in re.findall(r"\d+", colour)[:3])
    assert hexed == methods["rk45"]["colour"]
    # The summary: the law's label, the regime's label, and a decay time named for what it is on both sides of critical.
    expect(page.locator('#system [data-key="zeta"]')).to_contain_text(
        next(r["label"] for r in catalogue["regimes"] if r["name"] == "underdamped")
    )
    expect(page.locator('#system [data-key="decay"]').locator("xpath=..").locator("dt")).to_have_text("Decay time")
    expect(page.locator('#system [data-key="drag"]')).to_contain_text(f"law used: {laws['stokes']['label']}")


@pytest.mark.browser
def test_a_drag_law_shows_its_own_fields_and_formula_and_takes_its_truth(open_page, server):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    catalogue = _catalogue(server)
    for law in catalogue["drag_laws"]:
        page.select_option("#drag", law["name"])
        expect(page.locator("#drag-law .law-formula")).to_have_text(law["formula"])
        for name in {f for other in catalogue["drag_laws"] for f in other["fields"]}:
            if name in law["fields"]:
                expect(page.locator(f"#{name}")).to_be_visible()
            else:
                expect(page.locator(f"#{name}")).to_be_hidden()
        truth = law["truth"]
        expect(page.locator(f"#method-{truth}")).to_be_checked()
        if not law["exact"]:
            expect(page.locator("#method-exact")).not_to_be_checked()


@pytest.mark.browser
def test_the_run_asks_for_the_energy_terms_but_the_link_does_not_carry_them(open_page, server):
    from playwright.sync_api import expect

    w = open_page("/?methods=rk4,exact&max_points=100")
    w.wait_run(1)
    page = w.page
    with page.expect_request("**/simulate?*") as sent:
        page.click("#run")
    w.wait_run(2)
    assert "energy_terms=true" in sent.value.url
    for link in (
        page.url,
        page.input_value("#share-url"),
        page.get_attribute("#permalink", "href"),
        page.get_attribute("#download-csv", "href"),
    ):
        assert "energy_terms" not in link
    expect(page.locator('[data-legend="energy"] li')).to_have_text(
        ["kinetic", "potential", "dissipated by drag", "total", "method's error"]
    )
    # The plot shows the service's terms of the chosen method: its range is theirs, padded by 5 %.
    answer = _api(server, f"{page.evaluate('location.search.slice(1)')}&energy_terms=true")
    for method in ("rk4", "exact"):
        page.select_option("#energy-method", method)
        values = [
            v
            for k in ("kinetic_energy_j", "potential_energy_j", "dissipated_energy_j", "energy_j", "energy_error_j")
            for v in answer["results"][method][k]
        ]
        lo, hi = min(values), max(values)
        pad = (hi - lo) * 0.05
        expect(page.locator("#plot-e")).to_have_attribute("data-series", "5")
        shown = [float(v) for v in page.get_attribute("#plot-e", "data-y-range").split(",")]
        assert shown == pytest.approx([lo - pad, hi + pad], rel=1e-9, abs=1e-15)


@pytest.mark.browser
def test_a_refused_critical_preset_is_explained_and_changes_nothing(open_page):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    before = _boxes(page)
    # A stiff spring on a tiny sphere needs a viscosity above the largest allowed: the service refuses.
    page.fill("#spring_constant_n_per_m", "1000000")
    page.fill("#radius_m", "0.000001")
    with page.expect_response("**/critical-damping") as answer:
        page.click('[data-preset="critical"]')
    assert answer.value.status == 422
    w.expected_error("status of 422")
    expect(page.locator("#form-error")).to_be_visible()
    expect(page.locator("#form-error")).to_contain_text("viscosity_pa_s")
    expect(page.locator("#status")).to_contain_text("cannot make these values")
    expect(page.locator("#fluid")).to_have_value("water")
    expect(page.locator("#results")).to_have_attribute("data-run", "1")
    assert _boxes(page) == before
    # A field the browser refuses is marked and nothing is sent.
    posted: list[str] = []
    page.on("request", lambda r: "/critical-damping" in r.url and posted.append(r.url))
    page.fill("#mass_kg", "-1")
    page.click('[data-preset="critical"]')
    expect(page.locator("#mass_kg-error")).to_be_visible()
    assert posted == []


@pytest.mark.browser
def test_the_sample_record_is_fitted_and_names_its_fluid(open_page, server):
    """Load the shipped sample (it sets the form's sphere and fluid), fit it: the page shows what POST /fit answers."""
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    page.click("#fit-sample")
    expect(page.locator("#fluid")).to_have_value("olive_oil")
    expect(page.locator("#temperature_c")).to_have_value("20")
    expect(page.locator("#fit-text")).to_have_value(re.compile(r"^mass_A\n"))
    with page.expect_request("**/fit") as sent:
        page.click("#run-fit")
    expect(page.locator("#measure")).to_have_attribute("data-run", "1")
    body = sent.value.post_data_json
    assert body["fluid"] == "olive_oil"
    assert body["mass_kg"] == 0.05
    assert "density_kg_m3" not in body
    assert body["unknowns"] == ["viscosity_pa_s", "initial_position_m", "initial_velocity_m_per_s", "equilibrium_offset_m"]
    expected = httpx.post(f"{server}/fit", json=body, timeout=30).json()
    eta = expected["estimates"]["viscosity_pa_s"]
    expect(page.locator("#measure-status")).to_contain_text(f"η = {format_number(page, eta['value'], 4)}")
    expect(page.locator("#fit-matches li").first).to_contain_text("Olive oil")
    expect(page.locator("#fit-estimates tbody tr")).to_have_count(4)
    assert page.get_attribute("#plot-fit", "data-series") == "2"
    expect(page.locator("#fit-quick")).to_contain_text("logarithmic decrement")


@pytest.mark.browser
def test_a_mixtures_state_and_curve_follow_the_form(open_page, server):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    expect(page.locator('[data-field="mass_fraction"]')).to_be_hidden()
    page.select_option("#fluid", "glycerol_water")
    expect(page.locator('[data-field="mass_fraction"]')).to_be_visible()
    page.fill("#temperature_c", "23.5")
    page.fill("#mass_fraction", "0.7")
    state = httpx.get(f"{server}/fluids/glycerol_water", params={"temperature_c": 23.5, "mass_fraction": 0.7}, timeout=30).json()
    expect(page.locator("#fluid-state .fluid-at")).to_contain_text(f"η = {format_number(page, state['viscosity_pa_s'], 4)}")
    expect(page.locator("#fluid-state .fluid-at")).to_contain_text("± 5 %")
    expect(page.locator("#fluid-curve")).to_have_attribute("data-marked", f"23.5,{state['viscosity_pa_s']}")
    assert page.get_attribute("#fluid-curve", "data-points") == "61"
    page.select_option("#fluid", "blood")
    expect(page.locator("#fluid-state .fluid-model")).to_contain_text("A fixed point")
    expect(page.locator('[data-field="mass_fraction"]')).to_be_hidden()


# Holds every answer about one fluid's state (GET /fluids/{id} and its curve) until window.__release().
HOLD_FLUID_STATES_JS = """
(() => {
  const fetchNow = window.fetch.bind(window);
  let release;
  const gate = new Promise((done) => (release = done));
  window.__asked = [];
  window.__release = release;
  window.fetch = (input, init) => {
    const url = String(input?.url ?? input);
    if (!url.includes('/fluids/')) return fetchNow(input, init);
    window.__asked.push(url);
    return gate.then(() => fetchNow(input, init));
  };
})();
"""


@pytest.mark.browser
@pytest.mark.parametrize("fluid", ["water", "glycerol_water", "honey"])
def test_nothing_below_the_fluid_moves_when_its_state_arrives(open_page, fluid):
    """The fluid's box is described from the table at once; the answers of GET /fluids/{id} and its curve,
    held back here until the box is measured, then change no line's height (a jump would move what is read)."""
    from playwright.sync_api import expect

    w = open_page()
    page = w.page
    page.add_init_script(HOLD_FLUID_STATES_JS)
    page.reload()
    w.wait_run(1)
    page.select_option("#fluid", fluid)
    box = page.locator("#fluid-state")
    expect(box).to_have_attribute("data-state", "loading")
    page.wait_for_function(f"() => window.__asked.some((url) => url.includes('/fluids/{fluid}'))")
    below = "document.querySelector('#fluid-state').closest('fieldset').nextElementSibling"
    top = f"{below}.getBoundingClientRect().top + scrollY"
    before = page.evaluate(top)
    lines = page.evaluate("[...document.querySelectorAll('#fluid-state p')].map((p) => p.textContent)")
    assert all(lines), lines
    page.evaluate("window.__release()")
    expect(box).to_have_attribute("data-state", "shown")
    assert page.evaluate(top) == before
    assert page.evaluate("[...document.querySelectorAll('#fluid-state p')].map((p) => p.textContent)") == lines


@pytest.mark.browser
def test_the_map_draws_the_sweep_and_takes_a_cell_into_the_form(open_page, server):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    with page.expect_request("**/sweep") as sent:
        page.click("#run-map")
    expect(page.locator("#map")).to_have_attribute("data-run", "1")
    body = sent.value.post_data_json
    assert [a["field"] for a in body["axes"]] == ["radius_m", "viscosity_pa_s"]
    assert "radius_m" not in body["base"]
    expected = httpx.post(f"{server}/sweep", json=body, timeout=30).json()
    assert page.get_attribute("#plot-map", "data-shape") == "30x40"
    page.focus("#plot-map")
    page.keyboard.press("ArrowUp")
    page.keyboard.press("ArrowRight")
    zeta = expected["metrics"]["damping_ratio"][1][1]
    expect(page.locator("#map-readout")).to_contain_text(f"damping_ratio = {format_number(page, zeta, 4)}")
    page.keyboard.press("Enter")
    expect(page.locator("#fluid")).to_have_value("custom")  # a swept viscosity: the case's own custom fluid
    # The cell's values as a hand would type them: four significant digits.
    assert float(page.input_value("#radius_m")) == pytest.approx(expected["axes"][0]["values"][1], rel=5e-4)
    assert float(page.input_value("#viscosity_pa_s")) == pytest.approx(expected["axes"][1]["values"][1], rel=5e-4)
    assert len(page.input_value("#radius_m").replace("0.", "").lstrip("0")) <= 4


@pytest.mark.browser
def test_the_uncertainty_view_shows_the_services_band_and_indices(open_page, server):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    page.select_option("#fluid", "glycerol_water")
    with page.expect_request("**/uncertainty") as sent:
        page.click("#run-uncertainty")
    expect(page.locator("#uncertainty")).to_have_attribute("data-run", "1")
    body = sent.value.post_data_json
    assert [i["field"] for i in body["inputs"]] == ["radius_m", "temperature_c"]
    assert "radius_m" not in body["base"]
    expected = httpx.post(f"{server}/uncertainty", json=body, timeout=30).json()
    first = expected["sobol"]["first_order"]["temperature_c"]["index"]
    expect(page.locator("#u-sobol")).to_contain_text(f"first-order {format_number(page, first, 3)}")
    assert page.get_attribute("#plot-band", "data-series") == "5"


# ---------------------------------------------------------------- the live bench


@pytest.mark.browser
def test_a_live_slider_reruns_and_the_animation_goes_on_from_the_same_time(open_page, server):
    from playwright.sync_api import expect

    w = open_page("/?methods=rk4,exact&max_points=200")
    w.wait_run(1)
    page = w.page
    page.locator("#scrub").fill("2.5")
    expect(page.locator("#clock")).to_have_attribute("data-time", "2.5")
    # A slider moved by the keyboard: one step up on a log scale from 1 g to 10 kg.
    sent: list[str] = []
    page.on("request", lambda r: "/simulate" in r.url and sent.append(r.url))
    page.focus("#spring_constant_n_per_m-live")
    page.evaluate(KEY_TIMES_JS, "#spring_constant_n_per_m-live")
    for _ in range(40):
        page.keyboard.press("ArrowRight")
    k = page.input_value("#spring_constant_n_per_m")
    assert float(k) > 10.0  # the field follows the slider
    expect(page.locator("#results")).to_have_attribute("data-query", re.compile(rf"spring_constant_n_per_m={re.escape(k)}(&|$)"))
    expect(page.locator("#results")).to_have_attribute("aria-busy", "false")
    # A run starts once the keys pause for the debounce: a pause longer than it (a slow machine's keys) may start
    # one more, and the run still in flight when the keys resume one more still.
    times = page.evaluate("window.__keyTimes")
    assert len(times) == 40
    debounce_ms = page.evaluate("async () => (await import('/static/live.js')).LIVE_DEBOUNCE_MS")
    pauses = sum(1 for a, b in itertools.pairwise(times) if b - a >= debounce_ms)
    assert len(sent) <= 2 + 2 * pauses, f"a burst of moves asks for a few runs, not one per step: {len(sent)} ({pauses} pauses)"
    assert len(sent) < 10
    # The final states are the service's for the new spring constant, and the clock has not gone back to 0.
    query = page.evaluate("document.getElementById('results').dataset.query")
    answer = _api(server, query)
    shown = _boxes(page)["exact"]["final-x"]
    assert shown == format_number(page, answer["results"]["exact"]["final"]["x_m"])
    assert float(page.get_attribute("#clock", "data-time")) == 2.5
    expect(page.locator("#stale-note")).to_be_hidden()


@pytest.mark.browser
def test_an_edit_marks_the_results_out_of_date_and_turns_their_links_off(open_page):
    from playwright.sync_api import expect

    w = open_page("/?methods=rk4,exact&max_points=100")
    w.wait_run(1)
    page = w.page
    expect(page.locator("#stale-note")).to_be_hidden()
    page.fill("#mass_kg", "0.8")
    expect(page.locator("#stale-note")).to_be_visible()
    expect(page.locator("#results")).to_have_attribute("data-stale", "true")
    expect(page.locator("#share-url")).to_be_disabled()
    expect(page.locator("#copy-link")).to_be_disabled()
    for link in ("#permalink", "#download-csv", "#download-json"):
        assert page.get_attribute(link, "href") is None
        assert page.get_attribute(link, "aria-disabled") == "true"
    # Put back, the form asks for the run on screen again: nothing is out of date.
    page.fill("#mass_kg", "0.5")
    expect(page.locator("#stale-note")).to_be_hidden()
    assert page.get_attribute("#permalink", "href")
    page.fill("#mass_kg", "0.8")
    page.click("#run")
    w.wait_run(2)
    expect(page.locator("#stale-note")).to_be_hidden()
    expect(page.locator("#share-url")).to_be_enabled()
    assert "mass_kg=0.8" in (page.get_attribute("#download-csv", "href") or "")


@pytest.mark.browser
def test_dragging_the_sphere_sets_x0_and_runs_from_there(open_page, server):
    from playwright.sync_api import expect

    w = open_page("/?methods=rk4,exact&max_points=100")
    w.wait_run(1)
    page = w.page
    scene = page.locator("#scene")
    left, middle = w.point("#scene", 0, 0.5)
    start_px = float(scene.get_attribute("data-sphere-px"))
    page.mouse.move(left + start_px, middle)
    page.mouse.down()
    page.mouse.move(left + start_px - 60, middle, steps=6)
    held = float(page.input_value("#initial_position_m"))
    assert held < 0.1  # moved towards the wall
    page.mouse.up()
    w.wait_run(2)
    x0 = page.input_value("#initial_position_m")
    assert float(x0) == held
    answer = _api(server, page.evaluate("document.getElementById('results').dataset.query"))
    assert answer["parameters"]["initial_position_m"] == pytest.approx(held)
    assert float(scene.get_attribute("data-sphere-x-m")) == pytest.approx(held)  # at t = 0, where it was let go
    expect(page.locator("#clock")).to_have_attribute("data-time", "0")
    # The keyboard moves it too: the canvas is a slider with the start position as its value.
    scene.focus()
    expect(scene).to_have_attribute("role", "slider")
    page.keyboard.press("ArrowRight")
    w.wait_run(3)
    assert float(page.input_value("#initial_position_m")) > held
    expect(scene).to_have_attribute("aria-valuenow", page.input_value("#initial_position_m"))


@pytest.mark.browser
def test_a_decimal_comma_is_read_as_a_decimal_separator_or_refused_never_dropped(open_page):
    from playwright.sync_api import expect

    w = open_page("/?methods=rk4,exact&max_points=100")
    w.wait_run(1)
    page = w.page
    page.fill("#mass_kg", "1,5")
    page.click("#run")
    w.wait_run(2)
    expect(page.locator("#results")).to_have_attribute("data-query", re.compile(r"mass_kg=1\.5(&|$)"))
    page.fill("#mass_kg", "1,500.5")
    page.click("#run")
    error = page.locator("#mass_kg-error")
    expect(error).to_contain_text("Mass: use one decimal separator")
    expect(error.locator(".api-message")).to_contain_text("mass_kg:")  # the API's name, on a line of its own
    expect(page.locator("#results")).to_have_attribute("data-run", "2")


@pytest.mark.browser
def test_a_preset_shows_it_is_the_one_in_use_until_an_edit(open_page):
    from playwright.sync_api import expect

    w = open_page()
    w.wait_run(1)
    page = w.page
    presets = page.locator("[data-preset]")
    assert presets.count() >= 2
    for k in range(presets.count()):
        expect(presets.nth(k)).to_have_attribute("aria-pressed", "false")
    first = presets.nth(0)
    first.click()
    w.wait_run(2)
    expect(first).to_have_attribute("aria-pressed", "true")
    page.fill("#mass_kg", "0.9")
    expect(first).to_have_attribute("aria-pressed", "false")


@pytest.mark.browser
def test_a_pinned_run_is_drawn_beside_the_next_in_step_in_one_plot_and_one_table(open_page, server):
    from playwright.sync_api import expect

    w = open_page("/?methods=rk4,exact&max_points=200")
    w.wait_run(1)
    page = w.page
    first_query = page.evaluate("document.getElementById('results').dataset.query")
    page.click("#pin")
    expect(page.locator("#pin")).to_have_attribute("aria-pressed", "true")
    expect(page.locator("#pinned-panel")).to_be_visible()
    page.fill("#mass_kg", "2")
    page.click("#run")
    w.wait_run(2)
    # The table: the current run's methods, then the pinned run's.
    expect(page.locator("#final-table tbody tr")).to_have_count(4)
    expect(page.locator('#final-table tbody tr[data-pinned="true"]')).to_have_count(2)
    # The x(t) plot: the current run's two curves and the pinned run's two.
    expect(page.locator("#plot-x")).to_have_attribute("data-series", "4")
    # Both tanks on one clock: at 2.5 s each sphere is where its own run has it.
    page.locator("#scrub").fill("2.5")
    expect(page.locator("#scene-pinned")).to_have_attribute("data-time", "2.5")
    first = _api(server, first_query)
    second = _api(server, page.evaluate("document.getElementById('results').dataset.query"))
    k = first["t_s"].index(2.5)
    assert float(page.get_attribute("#scene-pinned", "data-sphere-x-m")) == pytest.approx(first["results"]["exact"]["x_m"][k], abs=1e-12)
    k = second["t_s"].index(2.5)
    assert float(page.get_attribute("#scene", "data-sphere-x-m")) == pytest.approx(second["results"]["exact"]["x_m"][k], abs=1e-12)
    # Unpinned, the bench is one run again.
    page.click("#pin")
    expect(page.locator("#pinned-panel")).to_be_hidden()
    expect(page.locator("#final-table tbody tr")).to_have_count(2)
    expect(page.locator("#plot-x")).to_have_attribute("data-series", "2")


@pytest.mark.browser
def test_the_ruler_stopwatch_and_velocity_arrow_read_the_bench(open_page, server):
    from playwright.sync_api import expect

    w = open_page("/?methods=rk4,exact&max_points=200")
    w.wait_run(1)
    page = w.page
    scene = page.locator("#scene")
    # The ruler: a nice length to scale, taken and moved by the pointer.
    page.click("#tool-ruler")
    length = float(scene.get_attribute("data-ruler"))
    assert length > 0
    assert round(length / 10 ** math.floor(math.log10(length)), 9) in (1, 2, 5)
    left, top = w.point("#scene", 0, 0)
    zero = float(scene.get_attribute("data-ruler-zero-m"))
    px, py = (float(v) for v in scene.get_attribute("data-ruler-at").split(","))
    page.mouse.move(left + px + 20, top + py)
    page.mouse.down()
    page.mouse.move(left + px + 70, top + py, steps=4)
    page.mouse.up()
    moved = float(scene.get_attribute("data-ruler-zero-m"))
    assert moved > zero  # carried 50 px along the motion
    assert float(page.input_value("#initial_position_m")) == 0.1  # the sphere stayed where it was
    # The velocity arrow points the way the sphere moves (the service's velocity at that time).
    page.click("#tool-arrows")
    answer = _api(server, page.evaluate("document.getElementById('results').dataset.query"))
    k = answer["t_s"].index(0.5)
    page.locator("#scrub").fill("0.5")
    expect(scene).to_have_attribute("data-time", "0.5")
    arrow = float(scene.get_attribute("data-arrow-px"))
    assert math.copysign(1, arrow) == math.copysign(1, answer["results"]["exact"]["v_m_per_s"][k])
    # The forces: the spring's towards the rest position, the drag's against the motion, as the service sent them.
    page.click("#tool-forces")
    energy = _api(server, page.evaluate("document.getElementById('results').dataset.query") + "&energy_terms=true")["results"]["exact"]
    expect(scene).to_have_attribute("data-force-px", re.compile(r"^-?\d"))
    spring_px, drag_px = (float(v) for v in scene.get_attribute("data-force-px").split(","))
    assert math.copysign(1, spring_px) == math.copysign(1, energy["spring_force_n"][k])
    assert math.copysign(1, drag_px) == -math.copysign(1, energy["v_m_per_s"][k])
    # The stopwatch runs on the simulated clock: started at 0.5 s, stopped later, it reads the difference.
    page.click("#watch")
    expect(page.locator("#play")).to_have_attribute("aria-pressed", "true")
    expect(page.locator("#watch-lap")).to_be_enabled()
    page.wait_for_function("() => Number(document.getElementById('clock').dataset.time) > 1.2")
    page.click("#watch-lap")
    page.click("#watch")
    page.click("#play")  # pause the animation
    elapsed = float(page.get_attribute("#watch-reading", "data-elapsed"))
    now = float(page.get_attribute("#clock", "data-time"))
    assert 0.7 < elapsed <= now - 0.5 + 1e-9
    expect(page.locator("#watch-laps li")).to_have_count(1)


@pytest.mark.browser
def test_lab_units_in_the_form_si_in_the_api_and_the_link_says_which(open_page):
    from playwright.sync_api import expect

    w = open_page("/?methods=rk4,exact&max_points=100")
    w.wait_run(1)
    page = w.page
    page.select_option("#mass_kg-unit", "g")
    expect(page.locator("#mass_kg")).to_have_value("500")
    page.select_option("#radius_m-unit", "mm")
    expect(page.locator("#radius_m")).to_have_value("50")
    expect(page.locator("#stale-note")).to_be_hidden()  # the same run, shown in other units
    page.fill("#mass_kg", "750")
    page.click("#run")
    w.wait_run(2)
    query = page.evaluate("document.getElementById('results').dataset.query")
    assert re.search(r"(^|&)mass_kg=0\.75(&|$)", query)
    assert re.search(r"(^|&)radius_m=0\.05(&|$)", query)
    assert "units" not in query  # the API stays SI
    link = page.input_value("#share-url")
    assert "units=mass_kg:g,radius_m:mm" in link
    other = open_page(link, context=page.context)
    other.wait_run(1)
    expect(other.page.locator("#mass_kg")).to_have_value("750")
    expect(other.page.locator("#mass_kg-unit")).to_have_value("g")
    expect(other.page.locator("#radius_m")).to_have_value("50")


# ---------------------------------------------------------------- languages


@pytest.mark.browser
def test_a_german_browser_gets_the_page_in_german_with_decimal_commas(open_page, server):
    from playwright.sync_api import expect

    w = open_page("/?mass_kg=0.25&methods=rk4,exact", locale="de-DE")
    page = w.page
    w.wait_run(1)
    assert page.get_attribute("html", "lang") == "de"
    expect(page.locator("#run")).to_have_text("Simulation starten")
    expect(page.locator('label[for="spring_constant_n_per_m"]')).to_contain_text("Federkonstante")
    expect(page.locator("#status")).to_contain_text("Verfahren")
    answer = httpx.get(f"{server}/simulate?mass_kg=0.25&methods=rk4,exact", timeout=30).json()
    x = answer["results"]["rk4"]["final"]["x_m"]
    shown = page.text_content('[data-method="rk4"] [data-field="final-x"]')
    assert shown == format_number(page, x)
    assert "," in shown
    assert "." not in shown
    assert float(page.get_attribute('[data-method="rk4"] [data-field="final-x"]', "data-value") or "nan") == x
    # The share link keeps the run and names the language only where the browser's would differ: here it does not.
    assert "lang=" not in page.input_value("#share-url")
    # A decimal comma typed into the German form is read as a decimal point.
    page.fill("#mass_kg", "1,5")
    page.click("#run")
    w.wait_run(2)
    assert "mass_kg=1.5" in page.input_value("#share-url")


@pytest.mark.browser
def test_the_language_switch_goes_to_english_and_back_keeping_the_run(open_page):
    from playwright.sync_api import expect

    w = open_page("/?mass_kg=0.25&methods=rk4,exact", locale="de-DE")
    page = w.page
    w.wait_run(1)
    page.click('.languages a[data-lang="en"]')
    page.wait_for_url("**lang=en**")
    w.wait_run(1)
    assert page.get_attribute("html", "lang") == "en"
    expect(page.locator("#run")).to_have_text("Run simulation")
    assert page.input_value("#mass_kg") == "0.25"
    assert "lang=en" in page.input_value("#share-url")  # not the browser's language: the link says so
    page.keyboard.press("Tab")
    link = page.locator('.languages a[data-lang="de"]')
    link.focus()
    page.keyboard.press("Enter")
    page.wait_for_url("**lang=de**")
    w.wait_run(1)
    assert page.get_attribute("html", "lang") == "de"
    assert page.input_value("#mass_kg") == "0.25"
    assert "mass_kg=0.25" in page.url


@pytest.mark.browser
def test_an_empty_temperature_slides_from_the_tables_and_a_custom_fluid_has_no_uncertain_state(open_page):
    from playwright.sync_api import expect

    w = open_page("/?methods=rk4,exact&max_points=100")
    w.wait_run(1)
    page = w.page
    # Water at its table's 20 °C: the empty field's slider sits there, so one step moves it by a step, not to 0 °C.
    expect(page.locator("#temperature_c")).to_have_value("")
    page.focus("#temperature_c-live")
    page.keyboard.press("ArrowRight")
    assert 19.5 < float(page.input_value("#temperature_c")) < 21.0
    w.wait_run(2)  # the slider runs live
    # A custom fluid has no temperature: its live run sends none (it would be refused), and the temperature cannot be
    # an uncertain input either; the page says so and sends nothing.
    page.select_option("#fluid", "custom")
    w.wait_run(3)
    assert "temperature_c" not in page.evaluate("document.getElementById('results').dataset.query")
    sent: list[str] = []
    page.on("request", lambda r: "/uncertainty" in r.url and sent.append(r.url))
    page.select_option("#u-field-0", "temperature_c")
    page.click("#run-uncertainty")
    expect(page.locator("#form-error")).to_contain_text("only for a fluid of the table")
    assert sent == []
