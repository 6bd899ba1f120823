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

from owlassembly.service.app import create_app

TOKEN = "test-token-0123456789"


def early_answer(port: int, path: str, length: int, token: str | None) -> tuple[int, bytes]:
    """POST ``path`` announcing a body of ``length`` bytes but send none of it: the service must
    answer (401 without a token, 413 over the cap) without waiting for the body. Returns the
    status and the response body. (Sending a large body instead races with that early answer:
    the server closes with the unread rest in its buffer, the kernel resets the connection, and
    the client can lose the response.)"""
    auth = f"Authorization: Bearer {token}\r\n" if token else ""
    head = (f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
            f"Content-Length: {length}\r\n{auth}\r\n").encode()
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(head)
        data = b""
        while True:
            end = data.find(b"\r\n\r\n")
            if end >= 0:
                headers = data[:end].decode("latin-1").lower().split("\r\n")
                n = next((int(h.split(":", 1)[1]) for h in headers if h.startswith("content-length:")), None)
                if n is not None and len(data) >= end + 4 + n:
                    break
            chunk = sock.recv(65536)
            if not chunk:
                break
            data += chunk
    status = int(data.split(b" ", 2)[1]) if data else 0
    return status, data.partition(b"\r\n\r\n")[2]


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

    def start(self) -> ServerThread:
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


@pytest.fixture
def early():
    """:func:`early_answer` (a fixture: ``from conftest import`` is ambiguous across packages)."""
    return early_answer
