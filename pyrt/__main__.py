"""``python -m pyrt`` is the ``pyrt`` command."""

import sys

from .cli import main

sys.exit(main())
