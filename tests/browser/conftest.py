"""Fixtures for the real-browser tests: a JupyterLab server and Debian's Chromium via Playwright.

The server runs on 127.0.0.1 with a free port and a random token (token authentication stays on),
serves a temporary copy of ``notebooks/`` (so Run All never touches the committed files) with
autosave off, a fresh settings/workspace directory (no restored tabs, no news pop-up) and all
cells rendered (no virtual scrolling). Chromium runs headless with a fresh profile. Everything
started here is stopped here.

Without ``/usr/bin/chromium`` the tests skip with the reason, unless ``LABKIT_REQUIRE_BROWSER=1``
(``.ci/run`` sets it after installing chromium), which turns the skip into a failure.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
SCREENSHOTS = ROOT / "artifacts" / "screenshots"
CHROMIUM = Path(os.environ.get("LABKIT_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    # WebGL without a GPU (plotly's 3-D scenes): Chromium's software renderer, which recent
    # versions enable only when asked
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
# JupyterLab user settings written for the test server (plugin id -> settings)
LAB_SETTINGS = {
    "@jupyterlab/notebook-extension/tracker": {"windowingMode": "none"},
    "@jupyterlab/docmanager-extension/plugin": {"autosave": False},
    "@jupyterlab/apputils-extension/notification": {"fetchNews": "false", "checkForUpdates": False},
}


def _require() -> bool:
    return os.environ.get("LABKIT_REQUIRE_BROWSER", "") == "1"


def _skip_or_fail(reason: str):
    if _require():
        pytest.fail(f"{reason} (LABKIT_REQUIRE_BROWSER=1)", pytrace=False)
    pytest.skip(reason)


@pytest.fixture(scope="session")
def chromium() -> Path:
    """Path of Debian's Chromium; skips (or fails under LABKIT_REQUIRE_BROWSER=1) when absent."""
    if not CHROMIUM.exists():
        _skip_or_fail(
            f"{CHROMIUM} not found: install it with `apt-get install chromium` "
            "to run the real-browser tests"
        )
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        _skip_or_fail("the python package playwright is not installed (see environment.txt)")
    return CHROMIUM


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass(frozen=True)
class LabServer:
    url: str  # http://127.0.0.1:PORT
    token: str
    root: Path  # the directory the server serves (a copy of notebooks/)
    log: Path

    def lab_url(self, notebook: str) -> str:
        """The notebook alone in a fresh workspace of its own (no tabs restored)."""
        ws = Path(notebook).stem.replace(" ", "_")
        return f"{self.url}/lab/workspaces/{ws}/tree/{notebook}?reset&token={self.token}"


def _wait_ready(url: str, token: str, proc: subprocess.Popen, log: Path, timeout: float = 90.0):
    deadline = time.monotonic() + timeout
    req = urllib.request.Request(f"{url}/api/status", headers={"Authorization": f"token {token}"})
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(
                f"JupyterLab exited with code {proc.returncode}:\n"
                f"{log.read_text(errors='replace')[-3000:]}"
            )
        try:
            with urllib.request.urlopen(req, timeout=2) as r:
                if r.status == 200:
                    return
        except (urllib.error.URLError, OSError):
            pass
        time.sleep(0.3)
    raise RuntimeError(
        f"JupyterLab did not answer within {timeout:.0f} s:\n"
        f"{log.read_text(errors='replace')[-3000:]}"
    )


def _stop(proc: subprocess.Popen) -> None:
    """Stop the server we started and its kernels (its own process group, by its id)."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)  # jupyter shuts its kernels down on SIGTERM
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # anything left in the group we created
    except (ProcessLookupError, PermissionError):
        pass
    if proc.poll() is None:
        proc.wait(timeout=10)


@pytest.fixture(scope="session")
def lab_server(chromium, tmp_path_factory) -> LabServer:
    """A JupyterLab server on a copy of notebooks/, stopped at the end of the session."""
    base = tmp_path_factory.mktemp("jupyterlab")
    root = base / "notebooks"
    shutil.copytree(NOTEBOOKS, root, ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
    settings = base / "settings"
    for plugin, values in LAB_SETTINGS.items():
        f = settings / f"{plugin}.jupyterlab-settings"
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(json.dumps(values))
    for d in ("config", "data", "runtime", "workspaces"):
        (base / d).mkdir()
    port, token = _free_port(), secrets.token_hex(24)
    env = dict(
        os.environ,
        JUPYTER_CONFIG_DIR=str(base / "config"),
        JUPYTER_DATA_DIR=str(base / "data"),
        JUPYTER_RUNTIME_DIR=str(base / "runtime"),
        JUPYTER_PLATFORM_DIRS="1",
        PYTHONUNBUFFERED="1",
    )
    cmd = [
        sys.executable,
        "-m",
        "jupyterlab",
        "--no-browser",
        "--ServerApp.ip=127.0.0.1",
        f"--ServerApp.port={port}",
        "--ServerApp.port_retries=0",
        f"--IdentityProvider.token={token}",
        f"--ServerApp.root_dir={root}",
        f"--LabApp.user_settings_dir={settings}",
        f"--LabApp.workspaces_dir={base / 'workspaces'}",
    ]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")
    log = base / "jupyterlab.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            cmd,
            cwd=root,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )
    try:
        url = f"http://127.0.0.1:{port}"
        _wait_ready(url, token, proc, log)
        yield LabServer(url=url, token=token, root=root, log=log)
    finally:
        _stop(proc)


@pytest.fixture(scope="session")
def browser_context(chromium, tmp_path_factory):
    """A headless Chromium with a fresh profile (Playwright persistent context)."""
    from playwright.sync_api import sync_playwright

    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            str(profile),
            executable_path=str(chromium),
            headless=True,
            args=CHROMIUM_ARGS,
            viewport={"width": 1600, "height": 1000},
            device_scale_factor=1,
        )
        try:
            yield ctx
        finally:
            ctx.close()


@pytest.fixture(scope="session")
def screenshot_dir() -> Path:
    """artifacts/screenshots (git-ignored)."""
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    return SCREENSHOTS
