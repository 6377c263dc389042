"""``python -m microrts_env.trace``: see :mod:`microrts_env.trace.cli`."""

from .cli import main

raise SystemExit(main())
