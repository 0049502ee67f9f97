"""``python -m tracer_bt`` is ``tracer-bt``."""

from tracer_bt.cli import main

raise SystemExit(main())
