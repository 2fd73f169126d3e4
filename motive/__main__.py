"""``python -m motive ...``: the ``motive`` command (:func:`motive.cli.main`)."""

import sys

from .cli import main

sys.exit(main())
