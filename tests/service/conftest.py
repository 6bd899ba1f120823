"""Run the service over real HTTP on 127.0.0.1: uvicorn in a background thread on a socket bound
here (port chosen by the OS), stopped in teardown. Loopback only, bounded waits."""

from __future__ import annotations

import socket
import threading
import time

import httpx
import pytest

uvicorn = pytest.importorskip("uvicorn")
pytest.importorskip("fastapi")

from owlassembly.service.app import create_app  # noqa: E402

TOKEN = "test-token-0123456789"


class ServerThread:
    def __init__(self, app, token: str = TOKEN) -> None:
        self.token = token
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.url = f"http://127.0.0.1:{self.port}"
        self.app = app
        config = uvicorn.Config(app, host="127.0.0.1", port=self.port, log_level="warning",
                                lifespan="on", timeout_graceful_shutdown=2)
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]},
                                       name=f"uvicorn-{self.port}", daemon=True)

    def start(self) -> "ServerThread":
        self.thread.start()
        deadline = time.monotonic() + 15
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() > deadline:
                raise RuntimeError("the test server did not start")
            time.sleep(0.01)
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(10)
        self.sock.close()
        assert not self.thread.is_alive(), "the test server did not stop"

    def client(self, token: str | None = "", **kw) -> httpx.Client:
        """A client sending ``token`` (default: the server's; ``None``: no Authorization header)."""
        token = self.token if token == "" else token
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        return httpx.Client(base_url=self.url, headers=headers, timeout=30.0, **kw)


@pytest.fixture
def start_server():
    """``start_server(db_path, token=TOKEN) -> ServerThread`` (running); all stopped at teardown."""
    running: list[ServerThread] = []

    def start(db_path, token: str = TOKEN, **kw) -> ServerThread:
        s = ServerThread(create_app(db_path, token, **kw), token).start()
        running.append(s)
        return s

    yield start
    for s in running:
        if s.thread.is_alive():
            s.stop()


@pytest.fixture
def server(start_server, tmp_path):
    return start_server(tmp_path / "journal.sqlite3")


@pytest.fixture
def client(server):
    with server.client() as c:
        yield c
