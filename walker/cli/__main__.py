"""``python -m walker.cli``: the ``walker`` command."""

import sys

from walker.cli.main import main

sys.exit(main())
