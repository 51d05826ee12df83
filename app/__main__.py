"""``python -m app``: the same as the ``guidedog`` command."""

from app.cli import main

raise SystemExit(main())
