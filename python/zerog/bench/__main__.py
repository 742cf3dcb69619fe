"""``python -m zerog.bench``: the same as the ``zerog bench`` console script."""

import sys

from . import main

sys.exit(main())
