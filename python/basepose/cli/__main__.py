"""``python -m basepose.cli``: the ``basepose`` command."""

import sys

from basepose.cli import main

sys.exit(main())
