"""``owlassembly serve``: the executive interface as an HTTP/JSON service (see :mod:`owlassembly.service`)."""

from __future__ import annotations

import argparse
import ipaddress
import os
import secrets
import sys

from .cli import register

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
DEFAULT_DB = "owlassembly-tasks.sqlite3"
TOKEN_ENV = "OWLASSEMBLY_TOKEN"


def is_loopback(host: str) -> bool:
    """``localhost`` or a loopback address literal (``127.0.0.0/8``, ``::1``)."""
    h = host.strip().strip("[]")
    if h.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(h).is_loopback
    except ValueError:
        return False


def _setup(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", default=DEFAULT_HOST,
                        help=f"address to bind (default {DEFAULT_HOST}; a non-loopback address needs --allow-remote)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"port (default {DEFAULT_PORT})")
    parser.add_argument("--db", default=DEFAULT_DB, metavar="PATH",
                        help=f"the SQLite journal of tasks (default ./{DEFAULT_DB}); created if missing")
    parser.add_argument("--token", default=None,
                        help=f"the bearer token clients must send (default ${TOKEN_ENV}; "
                             "if neither is set one is generated and printed once)")
    parser.add_argument("--allow-remote", action="store_true",
                        help="allow binding a non-loopback address (plain HTTP: put TLS in front of it)")
    parser.add_argument("--log-level", default="warning",
                        choices=("critical", "error", "warning", "info", "debug", "trace"))


def _run(args: argparse.Namespace) -> int:
    """Serve the executive interface over HTTP/JSON (token auth, loopback by default, SQLite journal)."""
    if not is_loopback(args.host) and not args.allow_remote:
        print(f"error: refusing to bind {args.host}: not a loopback address "
              "(pass --allow-remote to serve other machines)", file=sys.stderr)
        return 2
    if not 0 <= args.port <= 65535:
        print(f"error: --port {args.port} is out of range", file=sys.stderr)
        return 2
    token = args.token if args.token is not None else os.environ.get(TOKEN_ENV)
    if token is not None and not token.strip():
        print("error: the token is empty", file=sys.stderr)
        return 2
    generated = token is None
    if generated:
        token = secrets.token_urlsafe(32)
    try:
        import uvicorn

        from .service.app import create_app
    except ImportError as e:  # pragma: no cover - dependencies are declared
        print(f"error: the service needs fastapi and uvicorn ({e})", file=sys.stderr)
        return 1
    app = create_app(args.db, token)
    where = f"http://{'[' + args.host + ']' if ':' in args.host else args.host}:{args.port}"
    print(f"owlassembly service on {where} (journal {os.path.abspath(args.db)})", file=sys.stderr, flush=True)
    if generated:
        print(f"token: {token}", flush=True)
    config = uvicorn.Config(app, host=args.host, port=args.port, log_level=args.log_level,
                            timeout_graceful_shutdown=5)
    uvicorn.Server(config).run()
    return 0


register("serve", _setup, _run)
