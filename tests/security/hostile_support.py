"""Hostile-input suite (issue 11), shared helpers to run a command in a child process under a memory
limit and measure its peak RSS and time, and to assert a clean refusal (the documented exit code,
an ``error:`` line naming the file, no traceback)."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

import pytest

#: a child may use at most this much address space (a runaway parser dies instead of the machine)
AS_LIMIT = 3 * 1024 ** 3
#: the peak RSS a refused input may cost a child process (the issue's bound)
PEAK_MB = 200
#: and the wall time
SECONDS = 30


@dataclass
class Run:
    code: int
    out: str
    err: str
    peak_mb: float
    seconds: float


#: runs ``python -m MODULE ARGS`` under RLIMIT_AS and writes the process's own peak RSS (VmHWM
#: of its address space, which, unlike ru_maxrss, does not count the parent's pages inherited at
#: fork) to a file at exit
_LAUNCH = """
import atexit, resource, runpy, sys
limit, report, module = int(sys.argv[1]), sys.argv[2], sys.argv[3]
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
def _peak():
    with open("/proc/self/status") as fh, open(report, "w") as out:
        out.write(next((l.split()[1] for l in fh if l.startswith("VmHWM:")), "0"))
atexit.register(_peak)
sys.argv = [module] + sys.argv[4:]
runpy.run_module(module, run_name="__main__", alter_sys=True)
"""


def run_limited(args: list[str], *, timeout: float = SECONDS, cwd=None, module: str = "owlassembly") -> Run:
    """``python -m module ARGS`` in a child with RLIMIT_AS; its peak RSS (MB) and wall time."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    with tempfile.TemporaryDirectory() as d:
        report = os.path.join(d, "peak")
        t0 = time.monotonic()
        try:
            proc = subprocess.run([sys.executable, "-c", _LAUNCH, str(AS_LIMIT), report, module, *args],
                                  capture_output=True, timeout=timeout, cwd=cwd, env=env)
        except subprocess.TimeoutExpired:
            pytest.fail(f"{args} ran longer than {timeout} s")
        seconds = time.monotonic() - t0
        try:
            with open(report) as fh:
                peak_kb = int(fh.read() or 0)
        except FileNotFoundError:
            pytest.fail(f"{args}: the child did not report its peak memory (killed?): {proc.stderr[-2000:]!r}")
        return Run(proc.returncode, proc.stdout.decode("utf-8", "replace"), proc.stderr.decode("utf-8", "replace"),
                   peak_kb / 1024, seconds)


def assert_refused(code: int, err: str, *, expected_code: int = 1, names: str | None = None,
                   says: str | None = None) -> None:
    """The documented exit code, one ``error:`` message (naming the file and saying why), no traceback."""
    assert code == expected_code, (code, err[-2000:])
    assert "Traceback" not in err, err[-3000:]
    assert err.startswith("error: "), err[:500]
    if names is not None:
        assert names in err, (names, err[:500])
    if says is not None:
        assert says in err, (says, err[:500])


def peak_rss_mb() -> float:
    """This process's peak RSS so far (MB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


# the service fixtures (a uvicorn thread on 127.0.0.1) are the ones tests/service uses
def _service_fixtures():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "service" / "conftest.py"
    spec = importlib.util.spec_from_file_location("_owlassembly_service_conftest", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


_svc = _service_fixtures()
start_server = _svc.start_server
TOKEN = _svc.TOKEN

