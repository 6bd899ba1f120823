"""``python -m owlassembly``."""

from .cli import main

raise SystemExit(main())
