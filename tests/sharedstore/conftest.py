"""A real SPARQL 1.1 server for the shared-store tests: ``oxigraph serve`` (the `oxigraph` package
of the test extra) on a free loopback port, with its database in a temporary directory."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from optional_extras import need


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def oxigraph_binary() -> str:
    need("httpx")
    exe = Path(sys.executable).parent / "oxigraph"
    found = str(exe) if exe.exists() else shutil.which("oxigraph")
    if found is None:
        if os.environ.get("OWLASSEMBLY_REQUIRE_FIXTURES") == "1":
            pytest.fail("the `oxigraph` server binary is missing: install the test extra (pip install -e '.[test]')")
        pytest.skip("the `oxigraph` server binary is not installed (the test extra)")
    return found


class OxigraphServer:
    """``oxigraph serve --location DIR --bind 127.0.0.1:PORT``; :meth:`stop` and :meth:`start`
    again keep the port and the data (a restart mid-run)."""

    def __init__(self, exe: str, location: Path) -> None:
        self.exe, self.location, self.port = exe, location, _free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen | None = None

    def start(self) -> None:
        import httpx

        self.proc = subprocess.Popen([self.exe, "serve", "--location", str(self.location), "--bind",
                                      f"127.0.0.1:{self.port}"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                r = httpx.post(self.url + "/query", content=b"ASK {}", timeout=1,
                               headers={"Content-Type": "application/sparql-query",
                                        "Accept": "application/sparql-results+json"})
                if r.status_code == 200:
                    return
            except httpx.TransportError:
                pass
            if self.proc.poll() is not None:
                pytest.fail(f"oxigraph serve exited with {self.proc.returncode}")
            time.sleep(0.05)
        pytest.fail("oxigraph serve did not answer within 30 s")

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.proc = None


@pytest.fixture
def oxigraph(tmp_path):
    server = OxigraphServer(oxigraph_binary(), tmp_path / "oxigraph")
    server.start()
    try:
        yield server
    finally:
        server.stop()
