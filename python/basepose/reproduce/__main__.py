"""``python -m basepose.reproduce``."""

import sys

from basepose.reproduce import main

sys.exit(main())
