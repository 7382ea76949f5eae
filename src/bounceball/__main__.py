"""``python -m bounceball``: the command line (see :mod:`bounceball.cli`)."""
from .cli import main

raise SystemExit(main())
