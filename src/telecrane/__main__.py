"""``python -m telecrane`` is the same as the ``telecrane`` command."""

from telecrane.cli import main

raise SystemExit(main())
