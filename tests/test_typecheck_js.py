"""The page's JavaScript (app/static/*.js, served as written) type-checked from its JSDoc by TypeScript's tsc.

tsconfig.json at the repository's root says what is checked and how strictly; TypeScript itself is a development
dependency pinned by package-lock.json, installed here with ``npm ci`` when node_modules lacks it or is older than the
lock file. Without Node.js (or npm, when an install is due) the test is skipped, except in CI, where a missing tool is a
broken setup.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE_DIR = REPO  # the folder of package.json, package-lock.json and node_modules
CONFIG = REPO / "tsconfig.json"
LOCKFILE = PACKAGE_DIR / "package-lock.json"
TYPESCRIPT = PACKAGE_DIR / "node_modules" / "typescript"
# npm's own record of what it installed, written at the end of each install
INSTALLED = PACKAGE_DIR / "node_modules" / ".package-lock.json"
NPM_CI_TIMEOUT_S = 600
TSC_TIMEOUT_S = 180


def _tool(name: str) -> str:
    path = shutil.which(name)
    if path is None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"{name} is not installed (CI=true: the type check of the page's JavaScript may not be skipped)")
        pytest.skip(f"{name} is not installed")
    return path


def _install_due() -> bool:
    """Whether node_modules lacks the lock file's TypeScript, or was installed before the lock file last changed."""
    manifest = TYPESCRIPT / "package.json"
    if not manifest.is_file() or not INSTALLED.is_file():
        return True
    locked = json.loads(LOCKFILE.read_text(encoding="utf-8"))["packages"]["node_modules/typescript"]["version"]
    installed = json.loads(manifest.read_text(encoding="utf-8"))["version"]
    return installed != locked or INSTALLED.stat().st_mtime < LOCKFILE.stat().st_mtime


@contextlib.contextmanager
def _install_lock() -> Iterator[None]:
    """One install at a time in this working tree: ``npm ci`` empties node_modules before it fills it again."""
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock
        yield
        return
    digest = hashlib.sha256(str(PACKAGE_DIR).encode()).hexdigest()[:16]
    with (Path(tempfile.gettempdir()) / f"viscospring-npm-{digest}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _ensure_typescript() -> None:
    if not _install_due():
        return
    npm = _tool("npm")
    with _install_lock():
        if not _install_due():  # another run installed it while this one waited
            return
        done = subprocess.run(
            [npm, "ci", "--no-audit", "--no-fund"],
            cwd=PACKAGE_DIR,
            capture_output=True,
            text=True,
            timeout=NPM_CI_TIMEOUT_S,
            check=False,
        )
    assert done.returncode == 0, f"npm ci failed in {PACKAGE_DIR}:\n{done.stdout}\n{done.stderr}"


def test_page_javascript_type_checks() -> None:
    node = _tool("node")
    _ensure_typescript()
    with _install_lock():  # not while another run's npm ci has node_modules half empty
        done = subprocess.run(
            [node, str(TYPESCRIPT / "bin" / "tsc"), "-p", str(CONFIG), "--pretty", "false"],
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=TSC_TIMEOUT_S,
            check=False,
        )
    assert done.returncode == 0, f"tsc -p {CONFIG.name} found errors:\n{done.stdout}\n{done.stderr}"
