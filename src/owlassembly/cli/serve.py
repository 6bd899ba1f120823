"""``owlassembly serve``: the executive interface as an HTTP/JSON service (see :mod:`owlassembly.service`)."""

from __future__ import annotations

import argparse
import ipaddress
import os
import secrets
import sys

from .. import limits
from . import ros
from .common import Command
from .storeopts import add_store_args, serve_store, uses_store

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
DEFAULT_DB = "owlassembly-tasks.sqlite3"
TOKEN_ENV = "OWLASSEMBLY_TOKEN"


def bind_host(host: str) -> str:
    """The address to bind: ``[::1]`` (the URL form of an IPv6 literal) is ``::1``."""
    h = host.strip()
    if h.startswith("[") and h.endswith("]"):
        h = h[1:-1]
    return h


def is_loopback(host: str) -> bool:
    """``localhost`` or a loopback address literal (``127.0.0.0/8``, ``::1``, ``[::1]``)."""
    h = bind_host(host)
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
                        help=f"the SQLite journal of tasks (default ./{DEFAULT_DB}); created if missing. An "
                             "existing file must be a journal with all its tasks (see --init)")
    parser.add_argument("--init", action="store_true",
                        help="accept an empty (zero-byte) or emptied journal file and (re)initialise it; "
                             "without it such a file is refused rather than serving an empty task list")
    parser.add_argument("--data-root", action="append", dest="data_roots", metavar="DIR", default=None,
                        help="a directory task files (files, package_paths, catalog) may come from "
                             "(repeatable; default: the package roots, see `owlassembly load --help`). "
                             "Nothing outside them is read")
    parser.add_argument("--max-body", type=int, default=limits.MAX_BODY_BYTES, metavar="BYTES",
                        help=f"the largest request body (default {limits.MAX_BODY_BYTES}: 1 MiB)")
    parser.add_argument("--read-timeout", type=float, default=limits.READ_TIMEOUT_S, metavar="SECONDS",
                        help=f"the longest time reading one task file may take (default {limits.READ_TIMEOUT_S:g})")
    parser.add_argument("--max-live-tasks", type=int, default=limits.MAX_LIVE_TASKS, metavar="N",
                        help=f"tasks kept in memory (default {limits.MAX_LIVE_TASKS}); the least recently used "
                             "beyond it is evicted and resumed from the journal when next used")
    parser.add_argument("--token", default=None,
                        help=f"the bearer token clients must send (default ${TOKEN_ENV}; "
                             "if neither is set one is generated and printed once)")
    parser.add_argument("--allow-remote", action="store_true",
                        help="allow binding a non-loopback address (plain HTTP: put TLS in front of it)")
    parser.add_argument("--log-level", default="warning",
                        choices=("critical", "error", "warning", "info", "debug", "trace"))
    add_store_args(parser)
    ros.add_ros_args(parser, service=True)


def _run(args: argparse.Namespace) -> int:
    """Serve the executive interface over HTTP/JSON (token auth, loopback by default, SQLite journal)."""
    if not is_loopback(args.host) and not args.allow_remote:
        print(f"error: refusing to bind {args.host}: not a loopback address "
              "(pass --allow-remote to serve other machines)", file=sys.stderr)
        return 2
    if not 0 <= args.port <= 65535:
        print(f"error: --port {args.port} is out of range", file=sys.stderr)
        return 2
    for flag, value, low in (("--max-body", args.max_body, 1), ("--max-live-tasks", args.max_live_tasks, 1)):
        if value < low:
            print(f"error: {flag} must be at least {low}", file=sys.stderr)
            return 2
    if not args.read_timeout > 0:
        print("error: --read-timeout must be a positive number of seconds", file=sys.stderr)
        return 2
    for d in args.data_roots or ():
        if not os.path.isdir(d):
            print(f"error: --data-root {d}: no such directory", file=sys.stderr)
            return 2
    host = bind_host(args.host)
    token = args.token if args.token is not None else os.environ.get(TOKEN_ENV)
    if token is not None and not token.strip():
        print("error: the token is empty", file=sys.stderr)
        return 2
    generated = token is None
    if token is None:
        token = secrets.token_urlsafe(32)
    try:
        import uvicorn

        from ..service.app import create_app
    except ImportError as e:  # pragma: no cover - dependencies are declared
        print(f"error: the service needs fastapi and uvicorn ({e})", file=sys.stderr)
        return 1
    if args.foxglove is not None and args.foxglove == args.port:
        print(f"error: --foxglove {args.foxglove} is the service's --port; choose another port", file=sys.stderr)
        return 1
    store = serve_store(args) if uses_store(args) else None
    if store is not None and (args.record is not None or args.foxglove is not None):
        print("error: --record and --foxglove follow tasks on the embedded store; leave them out with --store",
              file=sys.stderr)
        return 1
    watcher = ros.service_watcher(args)   # --record / --foxglove (exit 1 on a bad directory or a port in use)
    try:
        app = create_app(args.db, token, data_roots=args.data_roots, max_body=args.max_body,
                         read_timeout=args.read_timeout, max_live_tasks=args.max_live_tasks, init=args.init,
                         watcher=watcher, store=store)
    except BaseException:
        if watcher is not None:
            watcher.close()
        raise
    where = f"http://{'[' + host + ']' if ':' in host else host}:{args.port}"
    roots = ", ".join(app.state.policy.roots)
    print(f"owlassembly service on {where} (journal {os.path.abspath(args.db)}; reads files under {roots})",
          file=sys.stderr, flush=True)
    if generated:
        print(f"token: {token}", flush=True)
    config = uvicorn.Config(app, host=host, port=args.port, log_level=args.log_level,
                            timeout_graceful_shutdown=5)
    uvicorn.Server(config).run()
    return 0

COMMANDS = [Command("serve", _setup, _run)]
