"""``python -m response.cli``: the same as the ``lvtorsion`` console script."""

import sys

from response.cli import main

sys.exit(main())
