"""``python -m granmix.cli``: the command line, as ``python -m granmix``."""

from granmix.cli.entry import main

raise SystemExit(main())
