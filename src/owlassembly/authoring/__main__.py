"""``python -m owlassembly.authoring PRODUCT.yaml [-o OUT.ttl]``: compile a product file to Turtle.

Exit codes: 0 written (or, with ``--check``, up to date), 1 bad input (the message names the file,
the line and the field) or an out-of-date output, 2 usage error."""

from __future__ import annotations

import argparse
import os
import sys

from ..errors import LoadError
from . import compile_turtle, read_model


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m owlassembly.authoring",
                                 description="Compile a product file (YAML) to OWL (Turtle).")
    ap.add_argument("source", help="the product file, e.g. src/owlassembly/models/products/plane.yaml")
    ap.add_argument("-o", "--output", help="write the Turtle here (default: standard output)")
    ap.add_argument("--no-scene", action="store_true", help="leave out the initial scene (TBox only)")
    ap.add_argument("--check", action="store_true",
                    help="with -o: do not write, exit 1 if the file is missing or differs from a fresh compile")
    args = ap.parse_args(argv)
    if args.check and not args.output:
        ap.error("--check needs -o")
    try:
        model = read_model(args.source)
        for w in model.warnings:   # e.g. an affordance that no connection consumes
            print(w, file=sys.stderr)
        text = compile_turtle(model, include_scene=not args.no_scene)
        if args.check:
            try:
                with open(args.output, encoding="utf-8") as fh:
                    same = fh.read() == text
            except FileNotFoundError:
                same = False
            if not same:
                print(f"{args.output} is out of date; regenerate it from {args.source}", file=sys.stderr)
                return 1
            return 0
        if args.output:
            tmp = args.output + ".tmp"   # written only when compilation succeeded
            with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
            os.replace(tmp, args.output)
        else:
            sys.stdout.write(text)
    except LoadError as e:  # bad input: the message names the file, the line and the field
        print(f"error: {e}", file=sys.stderr)
        return 1
    except OSError as e:  # the output cannot be written
        print(f"error: {getattr(e, 'filename', None) or args.output}: {e.strerror or e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
