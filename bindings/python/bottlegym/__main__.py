"""``python -m bottlegym``: the command line (:mod:`bottlegym.cli`)."""

from bottlegym.cli import main

raise SystemExit(main())
