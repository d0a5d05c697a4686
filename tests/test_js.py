"""The page's pure JavaScript functions under Node's built-in test runner (tests/js/*.test.mjs).

The service's own catalogue is handed to the Node tests (VISCOSPRING_CATALOGUE) so that they also check
the page's reading of it. Without Node the test is skipped, except in CI, where a missing Node is a broken setup.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import InProcessClient

REPO = Path(__file__).resolve().parents[1]
NODE_TIMEOUT_S = 120


def _node() -> str:
    node = shutil.which("node")
    if node is None:
        if os.environ.get("CI") == "true":
            pytest.fail("node is not installed (CI=true: the JavaScript tests may not be skipped)")
        pytest.skip("node is not installed")
    return node


def test_javascript_unit_tests_pass(client: InProcessClient, tmp_path: Path) -> None:
    node = _node()
    catalogue = client.get("/catalogue")
    assert catalogue.status_code == 200, catalogue.text
    path = tmp_path / "catalogue.json"
    path.write_text(json.dumps(catalogue.json()))
    done = subprocess.run(
        [node, "--test", "tests/js/"],
        cwd=REPO,
        env={**os.environ, "VISCOSPRING_CATALOGUE": str(path)},
        capture_output=True,
        text=True,
        timeout=NODE_TIMEOUT_S,
        check=False,
    )
    report = f"{done.stdout}\n{done.stderr}"
    assert done.returncode == 0, report
    assert "# fail 0" in done.stdout, report
    assert "# skipped 0" in done.stdout, report  # the catalogue test ran on the service's catalogue
