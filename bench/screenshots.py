"""Screenshots of the page for water, glycerin and blood at desktop and phone widths, and of its studies, into docs/images/.

    python bench/screenshots.py [--base-url http://127.0.0.1:8000]

Without --base-url the service is started on a free port and stopped afterwards. Chromium is taken
from CHROMIUM_PATH or PATH, as in the browser tests.
"""

from __future__ import annotations

import argparse
import shutil
import socket
import struct
import subprocess
import sys
import time
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import numpy as np
from playwright.sync_api import expect, sync_playwright

REPO = Path(__file__).resolve().parents[1]
IMAGES = REPO / "docs" / "images"  # where the README and the documentation site take them from
LAUNCH_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--no-first-run"]
# Each paper case with Euler beside RK4 and RK45, frozen at a moment when the sphere is off its rest position.
CASES = {"water": 2.2, "glycerin": 0.55, "blood": 2.2}
METHODS = "euler,rk4,rk45,exact"
DESKTOP = {"width": 1280, "height": 900}
PHONE = {"width": 360, "height": 800}
# The studies: glycerin with every explicit integrator; the fluids sorted by damping ratio.
STUDIES_QUERY = "/?fluid=glycerin&methods=euler,semi_implicit_euler,rk4,rk45,dop853,exact"
STUDIES_TABLE_ROWS = 12  # rows of the fluid table below the bar chart in the picture
MAX_BYTES = 400 * 1024  # larger screenshots are stored with a 256-colour palette
PALETTE = 256


def chromium_path() -> str:
    """CHROMIUM_PATH, else the first Chromium or Chrome on PATH."""
    import os

    for candidate in (os.environ.get("CHROMIUM_PATH"), *(shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome"))):
        if candidate:
            return candidate
    sys.exit("no Chromium found: set CHROMIUM_PATH")


@contextmanager
def service(base_url: str | None) -> Iterator[str]:
    """The given service, or a fresh one on a free port."""
    if base_url:
        yield base_url.rstrip("/")
        return
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    proc = subprocess.Popen(
        [sys.executable, "-m", "uvicorn", "--factory", "app.main:create_app", "--host", "127.0.0.1", "--port", str(port)],
        cwd=REPO,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                if httpx.get(f"{base}/healthz", timeout=1).status_code == 200:
                    break
            except httpx.TransportError:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise
            time.sleep(0.1)
        yield base
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def _chunks(data: bytes) -> Iterator[tuple[bytes, bytes]]:
    pos = 8
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        yield data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        pos += 12 + length


def read_rgb(path: Path) -> np.ndarray:
    """The pixels of an 8-bit RGB or RGBA PNG (as Chromium writes them), as an (h, w, 3) array."""
    header, idat = b"", bytearray()
    for kind, body in _chunks(path.read_bytes()):
        if kind == b"IHDR":
            header = body
        elif kind == b"IDAT":
            idat += body
    width, height, depth, colour = struct.unpack(">IIBB", header[:10])
    if depth != 8 or colour not in (2, 6):
        raise ValueError(f"{path}: unsupported PNG (depth {depth}, colour type {colour})")
    bpp = 3 if colour == 2 else 4
    stride = width * bpp
    raw = zlib.decompress(bytes(idat))
    out = np.zeros((height, stride), np.uint8)
    prev = [0] * stride
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)]
        if kind == 0:
            cur = list(line)
        elif kind == 1:
            cur = (np.frombuffer(line, np.uint8).reshape(-1, bpp).astype(np.int64).cumsum(axis=0) & 255).reshape(-1).tolist()
        elif kind == 2:
            cur = [(a + b) & 255 for a, b in zip(line, prev, strict=True)]
        else:
            cur = [0] * stride
            for i in range(stride):
                left = cur[i - bpp] if i >= bpp else 0
                up = prev[i]
                if kind == 3:
                    cur[i] = (line[i] + ((left + up) >> 1)) & 255
                    continue
                corner = prev[i - bpp] if i >= bpp else 0
                pa, pb, pc = abs(up - corner), abs(left - corner), abs(left + up - 2 * corner)
                predictor = left if pa <= pb and pa <= pc else (up if pb <= pc else corner)
                cur[i] = (line[i] + predictor) & 255
        out[y] = cur
        prev = cur
    return out.reshape(height, width, bpp)[:, :, :3]


def write_indexed(path: Path, rgb: np.ndarray) -> None:
    """Store the image with its most frequent colours as a palette, every other pixel at its nearest one."""
    height, width, _ = rgb.shape
    flat = rgb.reshape(-1, 3).astype(np.int32)
    keys = (flat[:, 0] << 16) | (flat[:, 1] << 8) | flat[:, 2]
    colours, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    # Half the palette: the commonest colours; the other half: the commonest colour of each of the
    # most populated 16-level colour cells, so that small patches of a rare hue keep their hue.
    by_count = np.argsort(counts)[::-1]
    keep = list(by_count[: PALETTE // 2])
    cells = ((colours >> 20) & 15) << 8 | ((colours >> 12) & 15) << 4 | ((colours >> 4) & 15)
    cell_totals = np.bincount(cells, weights=counts, minlength=4096)
    taken = set(cells[keep].tolist())
    for cell in np.argsort(cell_totals)[::-1]:
        if len(keep) == PALETTE or cell_totals[cell] == 0:
            break
        if cell in taken:
            continue
        members = np.flatnonzero(cells == cell)
        keep.append(members[np.argmax(counts[members])])
        taken.add(int(cell))
    keep = np.array(keep)
    palette = np.stack([(colours[keep] >> 16) & 255, (colours[keep] >> 8) & 255, colours[keep] & 255], axis=1)
    lookup = np.empty(len(colours), np.uint8)
    rgb_of = np.stack([(colours >> 16) & 255, (colours >> 8) & 255, colours & 255], axis=1)
    for start in range(0, len(colours), 4096):
        block = rgb_of[start : start + 4096, None, :] - palette[None, :, :]
        lookup[start : start + 4096] = np.argmin((block * block).sum(axis=2), axis=1)
    index = lookup[inverse].reshape(height, width)
    rows = np.hstack([np.zeros((height, 1), np.uint8), index]).tobytes()

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 3, 0, 0, 0))
    png += chunk(b"PLTE", palette.astype(np.uint8).tobytes()) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")
    path.write_bytes(png)


def shrink(path: Path) -> None:
    """Keep a screenshot under MAX_BYTES: a 256-colour palette loses nothing visible on a page of flat colours."""
    if path.stat().st_size > MAX_BYTES:
        write_indexed(path, read_rgb(path))


def studies_screenshot(page, path: Path) -> None:
    """The accuracy study and the fluid comparison of glycerin: the results column, from the study to the table's first rows."""
    page.goto(STUDIES_QUERY)
    expect(page.locator("#results")).to_have_attribute("data-state", "ready")
    page.click("#run-convergence")
    page.click("#run-comparison")
    expect(page.locator("#accuracy")).to_have_attribute("data-run", "1")
    expect(page.locator("#comparison")).to_have_attribute("data-run", "1")
    page.locator('#fluid-table thead th[data-key="damping_ratio"] button').click()
    expect(page.locator('#fluid-table thead th[data-key="damping_ratio"]')).to_have_attribute("aria-sort", "ascending")
    page.locator('#rungs details[data-method="rk4"] summary').click()
    page.mouse.move(0, 0)
    page.evaluate("document.activeElement.blur()")
    box = page.evaluate(
        """(rows) => {
            const top = document.getElementById("accuracy").getBoundingClientRect();
            const column = document.getElementById("results").getBoundingClientRect();
            const last = document.querySelectorAll("#fluid-table tbody tr")[rows - 1].getBoundingClientRect();
            return {x: column.left - 12, y: top.top + scrollY - 12, width: column.width + 24, height: last.bottom - top.top + 24};
        }""",
        STUDIES_TABLE_ROWS,
    )
    page.screenshot(path=path, full_page=True, clip={k: round(v) for k, v in box.items()})


def main() -> None:
    """Write docs/images/page-<fluid>-desktop.png, page-<fluid>-phone.png and page-studies-desktop.png."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base-url", help="a running service; default: start one")
    args = parser.parse_args()
    with service(args.base_url) as base, sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium_path(), args=LAUNCH_ARGS)
        for width_name, viewport in (("desktop", DESKTOP), ("phone", PHONE)):
            context = browser.new_context(viewport=viewport, device_scale_factor=1, base_url=base)
            page = context.new_page()
            for fluid, moment in CASES.items():
                page.goto(f"/?fluid={fluid}&methods={METHODS}")
                expect(page.locator("#results")).to_have_attribute("data-state", "ready")
                page.locator("#scrub").fill(str(moment))
                expect(page.locator("#clock")).to_have_attribute("data-time", str(moment))
                path = IMAGES / f"page-{fluid}-{width_name}.png"
                page.locator("#scrub").blur()
                if width_name == "desktop":
                    # From the header to the plots: the form, the animation, the boxes and all four plots.
                    bottom = page.evaluate("Math.ceil(document.querySelector('.plots').getBoundingClientRect().bottom + scrollY + 16)")
                    page.screenshot(path=path, full_page=True, clip={"x": 0, "y": 0, "width": viewport["width"], "height": bottom})
                else:
                    # The part a phone shows first after the form: the animation and the final boxes.
                    page.evaluate("scrollTo(0, document.querySelector('.scene-panel').getBoundingClientRect().top + scrollY - 10)")
                    page.screenshot(path=path)
                shrink(path)
                print(f"{path.relative_to(REPO)}: {path.stat().st_size // 1024} KB")
            if width_name == "desktop":
                path = IMAGES / "page-studies-desktop.png"
                studies_screenshot(page, path)
                shrink(path)
                print(f"{path.relative_to(REPO)}: {path.stat().st_size // 1024} KB")
            context.close()
        browser.close()


if __name__ == "__main__":
    main()
