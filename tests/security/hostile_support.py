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


def run_limited(args: list[str], *, timeout: float = SECONDS, cwd=None, module: str = "owlassembly") -> Run:
    """``python -m module ARGS`` in a child with RLIMIT_AS; its own peak RSS from wait4()."""
    def limit():  # pragma: no cover - runs in the child
        resource.setrlimit(resource.RLIMIT_AS, (AS_LIMIT, AS_LIMIT))

    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.monotonic()
        proc = subprocess.Popen([sys.executable, "-m", module, *args], stdout=out, stderr=err,
                                preexec_fn=limit, cwd=cwd, env=env)
        deadline = t0 + timeout
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() > deadline:
                proc.kill()
                os.wait4(proc.pid, 0)
                pytest.fail(f"{args} ran longer than {timeout} s")
            time.sleep(0.02)
        proc.returncode = os.waitstatus_to_exitcode(status)
        seconds = time.monotonic() - t0
        out.seek(0)
        err.seek(0)
        return Run(proc.returncode, out.read().decode("utf-8", "replace"), err.read().decode("utf-8", "replace"),
                   usage.ru_maxrss / 1024, seconds)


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


