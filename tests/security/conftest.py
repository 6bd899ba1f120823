"""Hostile-input suite (issue 11): the service fixtures of tests/service; the helpers are in
hostile_support.py."""

from __future__ import annotations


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

