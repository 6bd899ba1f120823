"""``python -m owlassembly``: the command line. Only the front end itself imports the command
package (``owlassembly.cli``, issue 13): the library never does, and this launcher looks it up
by name."""

from importlib import import_module

raise SystemExit(import_module("owlassembly.cli").main())
