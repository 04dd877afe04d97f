"""``python -m monolayer COMMAND ...``: the same as the ``monolayer`` console script."""

import sys

from monolayer.cli import main

sys.exit(main())
