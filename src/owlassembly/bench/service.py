"""Throughput and latency of the HTTP service (``owlassembly bench service``).

Starts ``owlassembly serve`` as its own process on a free loopback port (a fresh journal in a
temporary directory, a random token), creates ``--tasks`` tasks of a bundled product, and runs one
client thread per task for ``--duration`` seconds. A cycle is ``POST /tasks/{id}/next-action``
followed by ``POST /tasks/{id}/report`` (success) over a kept-alive HTTP/1.1 connection: what a
robot does once per executed action. A finished task is replaced by a new one (creating it is not
counted as a cycle, but its planning runs in the measured window). Reported: cycles per second
over all clients, and the latency of a cycle (median, p95, max), plus the server process's CPU
time (in all, and per cycle) and the number of tasks created in the window.
"""

from __future__ import annotations

import http.client
import json
import os
import secrets
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Client:
    def __init__(self, port: int, token: str) -> None:
        self.conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
        self.headers = {"Authorization": f"Bearer {token}", "Content-Type": "application/json"}

    def post(self, path: str, body: dict | None = None) -> tuple[int, dict]:
        self.conn.request("POST", path, body=json.dumps(body or {}), headers=self.headers)
        r = self.conn.getresponse()
        data = r.read()
        return r.status, (json.loads(data) if data else {})


def _server_cpu(pid: int) -> float | None:
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def run(product: str = "plane", tasks: int = 10, duration: float = 20.0, warmup: float = 2.0) -> dict:
    token = secrets.token_urlsafe(24)
    port = _free_port()
    tmp = tempfile.mkdtemp(prefix="owlassembly-bench-service-")
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    cmd = [sys.executable, "-m", "owlassembly", "serve", "--port", str(port), "--db", os.path.join(tmp, "journal.db"),
           "--token", token, "--max-live-tasks", str(max(16, 2 * tasks)), "--log-level", "error"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                c = http.client.HTTPConnection("127.0.0.1", port, timeout=2)
                c.request("GET", "/health")
                if c.getresponse().status == 200:
                    break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("the service did not start: " + ((proc.stderr.read() if proc.stderr else None) or b"").decode()[-2000:])
            time.sleep(0.1)
        lat: list[list[float]] = [[] for _ in range(tasks)]
        errors: list[str] = []
        created = [0]
        created_measured = [0]   # tasks created in the measured window (their planning is in it)
        start_evt = threading.Event()
        t_measure = [0.0, 0.0]

        def worker(i: int) -> None:
            cl = _Client(port, token)

            def new_task() -> str:
                st, body = cl.post("/tasks", {"product": product})
                if st != 201:
                    raise RuntimeError(f"create: {st} {body}")
                created[0] += 1
                return body["id"]
            try:
                tid = new_task()
                start_evt.wait()
                while True:
                    now = time.perf_counter()
                    if now >= t_measure[1]:
                        return
                    t0 = time.perf_counter()
                    st, a = cl.post(f"/tasks/{tid}/next-action")
                    if st != 200:
                        raise RuntimeError(f"next-action: {st} {a}")
                    if "id" not in a:  # finished (or stuck): a new task, not a cycle
                        tid = new_task()
                        if t0 >= t_measure[0]:
                            created_measured[0] += 1
                        continue
                    st, r = cl.post(f"/tasks/{tid}/report", {"action_id": a["id"], "success": True})
                    if st != 200:
                        raise RuntimeError(f"report: {st} {r}")
                    t1 = time.perf_counter()
                    if t0 >= t_measure[0]:
                        lat[i].append(t1 - t0)
            except Exception as e:  # reported, the bench fails
                errors.append(f"client {i}: {e}")

        threads = [threading.Thread(target=worker, args=(i,), daemon=True) for i in range(tasks)]
        for t in threads:
            t.start()
        time.sleep(0.5)
        while created[0] < tasks and not errors:
            time.sleep(0.05)
        now = time.perf_counter()
        t_measure[0], t_measure[1] = now + warmup, now + warmup + duration
        cpu0 = None
        start_evt.set()
        time.sleep(warmup)
        cpu0 = _server_cpu(proc.pid)
        for t in threads:
            t.join()
        cpu1 = _server_cpu(proc.pid)
        if errors:
            raise RuntimeError("; ".join(errors[:3]))
        all_lat = sorted(x for xs in lat for x in xs)
        n = len(all_lat)

        def pct(q):
            return all_lat[min(n - 1, round(q * (n - 1)))] if n else None
        return {"bench": "service", "product": product, "tasks": tasks, "duration_s": duration, "cycles": n,
                "cycles_per_s": n / duration, "median_ms": 1000 * statistics.median(all_lat) if n else None,
                "p95_ms": 1000 * pct(0.95) if n else None, "max_ms": 1000 * all_lat[-1] if n else None,
                "server_cpu_s": (cpu1 - cpu0) if cpu0 is not None and cpu1 is not None else None,
                "server_cpu_ms_per_cycle": (1000 * (cpu1 - cpu0) / n) if n and cpu0 is not None and cpu1 is not None
                else None,
                "tasks_created": created[0], "tasks_created_measured": created_measured[0]}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


def table(rec: dict) -> str:
    cpu = rec["server_cpu_s"]
    per = rec.get("server_cpu_ms_per_cycle")
    return ("| product | tasks (clients) | seconds | cycles | cycles/s | median ms | p95 ms | max ms | server CPU s "
            "| server CPU ms/cycle | tasks created |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|\n"
            f"| {rec['product']} | {rec['tasks']} | {rec['duration_s']:g} | {rec['cycles']} | {rec['cycles_per_s']:.1f} | "
            f"{rec['median_ms']:.2f} | {rec['p95_ms']:.2f} | {rec['max_ms']:.2f} | "
            f"{'–' if cpu is None else f'{cpu:.2f}'} | {'–' if per is None else f'{per:.1f}'} | "
            f"{rec.get('tasks_created_measured', '–')} |")
