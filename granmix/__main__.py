"""``python -m granmix``: the command line (:func:`granmix.cli.main`)."""

from granmix.cli import main

raise SystemExit(main())
