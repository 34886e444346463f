"""A small headless-Chromium driver over the DevTools protocol, for the browser tests.

Chromium is started with ``--remote-debugging-port=0`` and a fresh ``--user-data-dir``; the port
it chose is read from the ``DevToolsActivePort`` file it writes there, and one page target is
driven over a websocket (``websocket-client``). Every uncaught exception
(``Runtime.exceptionThrown``), ``console.error`` call (``Runtime.consoleAPICalled``) and browser
log entry of level error (``Log.entryAdded``, e.g. a WebGL context that could not be created) is
collected in :attr:`Browser.errors`.
"""

from __future__ import annotations

import base64
import io
import json
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

import numpy as np

#: The flags headless Chromium needs here (no sandbox as root, no GPU, no network chatter).
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",  # WebGL on the software rasteriser (plotly's 3-D scenes), no GPU needed
    "--hide-scrollbars",
)


def find_chromium() -> str | None:
    """The path of ``chromium`` or ``chromium-browser`` on PATH, or None."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One headless Chromium with one page, 1280 x 800 CSS pixels.

    Use as a context manager; :meth:`open` loads a file, :meth:`evaluate` runs JavaScript,
    :meth:`screenshot` returns an RGB array.
    """

    def __init__(self, binary: str, width: int = 1280, height: int = 800, timeout: float = 30.0) -> None:
        self.binary, self.width, self.height, self.timeout = binary, width, height, timeout
        self.errors: list[str] = []
        self._id = 0

    def __enter__(self) -> Browser:
        import websocket

        self._dir = tempfile.mkdtemp(prefix="smq-chromium-")
        self._proc = subprocess.Popen(
            [self.binary, *FLAGS, f"--user-data-dir={self._dir}", "--remote-debugging-port=0",
             f"--window-size={self.width},{self.height}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        port_file = Path(self._dir) / "DevToolsActivePort"
        deadline = time.monotonic() + self.timeout
        while not (port_file.exists() and len(port_file.read_text().split()) >= 2):
            if self._proc.poll() is not None or time.monotonic() > deadline:
                self.__exit__(None, None, None)
                raise RuntimeError("chromium did not start (no DevToolsActivePort)")
            time.sleep(0.05)
        port = int(port_file.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=self.timeout) as r:
            pages = [p for p in json.load(r) if p.get("type") == "page"]
        self._ws = websocket.create_connection(pages[0]["webSocketDebuggerUrl"], timeout=self.timeout,
                                               suppress_origin=True)  # fmt: skip
        for method in ("Runtime.enable", "Log.enable", "Page.enable"):
            self.call(method)
        self.call("Emulation.setDeviceMetricsOverride",
                  width=self.width, height=self.height, deviceScaleFactor=1, mobile=False)  # fmt: skip
        return self

    def __exit__(self, *exc: object) -> None:
        ws = getattr(self, "_ws", None)
        if ws is not None:
            ws.close()
        self._proc.terminate()
        try:
            self._proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        shutil.rmtree(self._dir, ignore_errors=True)

    def _event(self, msg: dict[str, Any]) -> None:
        method, p = msg.get("method"), msg.get("params", {})
        if method == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            self.errors.append(f"exception: {d.get('exception', {}).get('description') or d.get('text')}")
        elif method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            words = (str(a.get("value", a.get("description"))) for a in p["args"])
            self.errors.append("console.error: " + " ".join(words))
        elif method == "Log.entryAdded" and p["entry"].get("level") == "error":
            self.errors.append(f"log: {p['entry'].get('text')}")

    def call(self, method: str, wait_event: str | None = None, **params: Any) -> dict[str, Any]:
        """Send one command; return its result (after ``wait_event`` too, when given); events are collected."""
        self._id += 1
        self._ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        result: dict[str, Any] | None = None
        seen = wait_event is None
        deadline = time.monotonic() + self.timeout
        while result is None or not seen:
            if time.monotonic() > deadline:
                raise TimeoutError(f"{method}: no answer in {self.timeout} s")
            msg = json.loads(self._ws.recv())
            if msg.get("id") == self._id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                result = msg.get("result", {})
            elif "method" in msg:
                self._event(msg)
                seen = seen or msg["method"] == wait_event
        return result

    def open(self, path: Path) -> float:
        """Load a file and wait for its load event; returns the wall time it took [s]."""
        t0 = time.perf_counter()
        self.call("Page.navigate", wait_event="Page.loadEventFired", url=path.resolve().as_uri())
        return time.perf_counter() - t0

    def evaluate(self, expression: str, await_promise: bool = False) -> Any:
        """The value of a JavaScript expression (an exception in it is an error of the test, raised here)."""
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=await_promise)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression!r}: {r['exceptionDetails'].get('text')}")
        return r["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 10.0) -> None:
        """Poll until a JavaScript expression is truthy (TimeoutError otherwise)."""
        deadline = time.monotonic() + timeout
        while not self.evaluate(expression):
            if time.monotonic() > deadline:
                raise TimeoutError(f"{expression!r} still false after {timeout} s")
            time.sleep(0.05)

    def screenshot(self, clip: dict[str, float] | None = None) -> np.ndarray:
        """An RGB image, shape (h, w, 3), of the viewport or of ``clip`` (x, y, width, height in page px).

        The clip must lie in the viewport (scroll to it first): WebGL canvases out of view are not painted.
        """
        from PIL import Image

        params: dict[str, Any] = {"format": "png"}
        if clip is not None:
            params |= {"clip": clip | {"scale": 1}}
        data = base64.b64decode(self.call("Page.captureScreenshot", **params)["data"])
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))

    def drain(self, seconds: float = 0.2) -> None:
        """Read the events that arrive within ``seconds`` (late console errors)."""
        self._ws.settimeout(seconds)
        try:
            while True:
                self._event(json.loads(self._ws.recv()))
        except Exception:  # the websocket's timeout: nothing more arrived
            pass
        finally:
            self._ws.settimeout(self.timeout)
