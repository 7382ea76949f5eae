"""``python -m dem``: the command line (see :mod:`dem.cli`)."""
from .cli import main

raise SystemExit(main())
