"""``python -m microrts_env.trace``: see :mod:`microrts_env.trace`."""

from . import main

raise SystemExit(main())
