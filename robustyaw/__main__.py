"""``python -m robustyaw`` runs the command line (same as the ``robustyaw`` script)."""

import sys

from robustyaw.cli import main

sys.exit(main())
