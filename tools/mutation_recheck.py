"""Re-check surviving mutants of the last mutmut run (``make mutate``) against given tests, by
name, in one process, without touching mutmut's results: mutmut 3.10 forgets the verdicts of every
function a changed test file calls (docs/mutation.md), so tests added after a module's run are
checked here instead of by a new mutmut run.

Each mutant is switched on through mutmut's trampoline (the mutated copy of the sources in
``mutants/src`` is imported first) and the tests run with ``-x``; exit status 1 (a test failed) is
"killed", 0 "survived", anything else is reported as it is. Because tests were only added since the
run, a survivor killed here is killed by the current tests; one that survives here survived both.

Usage (from the repository root, after a mutmut run):

    PYTHONPATH=mutants/src .venv/bin/python tools/mutation_recheck.py \\
        --file owlassembly/agenda/planner.py [--function NAME ...] [--mutant NAME ...] [--json OUT] -- TESTS...

Without ``--function`` every survivor of the file is re-checked; ``--mutant`` names the mutants
to check instead (a survivor of an older run, or one not checked yet). ``--json`` writes
``{mutant: "killed" | "survived" | "rc=N"}`` for the docs' figures.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import re
import signal
import sys
from pathlib import Path

SURVIVED_CODES = {0, 5, 33}  # survived, no tests (mutmut 3's exit codes)


class _Timeout(BaseException):
    """Raised by the alarm: a BaseException, so that pytest does not report it as a failure."""


def survivors(meta: Path, functions: set[str]) -> list[str]:
    codes = json.loads(meta.read_text(encoding="utf-8")).get("exit_code_by_key", {})
    out = []
    for name, code in codes.items():
        fn = re.sub(r"__mutmut_\d+$", "", name).split("ǁ")[-1].split(".")[-1]
        if code in SURVIVED_CODES and (not functions or fn in functions):
            out.append(name)
    return out


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--" not in argv:
        print("usage: mutation_recheck.py --file REL [--function NAME ...] [--json OUT] -- TESTS...", file=sys.stderr)
        return 2
    cut = argv.index("--")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mutants", default="mutants", help="mutmut's working directory (default: mutants)")
    ap.add_argument("--file", required=True, help="the mutated file, e.g. owlassembly/agenda/planner.py")
    ap.add_argument("--function", action="append", default=[], help="only this function's survivors")
    ap.add_argument("--mutant", action="append", default=[],
                    help="check this mutant by name (any verdict, checked or not); repeatable, "
                         "instead of the survivors")
    ap.add_argument("--json", help="write the verdicts to this file")
    ap.add_argument("--timeout", type=float, default=60.0,
                    help="seconds (wall clock) before a mutant counts as killed by a timeout, as in mutmut")
    args = ap.parse_args(argv[:cut])
    tests = argv[cut + 1:]
    import pytest
    from mutmut.mutation.trampoline import set_mutant_under_test

    names = args.mutant or survivors(Path(args.mutants) / "src" / (args.file + ".meta"), set(args.function))
    verdicts: dict[str, str] = {}

    def alarm(_sig, _frame):
        raise _Timeout

    signal.signal(signal.SIGALRM, alarm)
    for name in names:
        set_mutant_under_test(name)
        buf = io.StringIO()
        signal.setitimer(signal.ITIMER_REAL, args.timeout)
        try:
            with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
                rc = pytest.main([*tests, "-x", "-q", "-p", "no:cacheprovider"])
            verdicts[name] = {1: "killed", 0: "survived"}.get(int(rc), f"rc={int(rc)}")
        except _Timeout:
            verdicts[name] = "timeout"
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        print(f"{verdicts[name]:9} {name}", flush=True)
    set_mutant_under_test("")
    killed = sum(v in ("killed", "timeout") for v in verdicts.values())
    print(f"{killed} of {len(verdicts)} mutants killed by {' '.join(tests)}")
    if args.json:
        Path(args.json).write_text(json.dumps(verdicts, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
