"""``python -m camrange.cli``: the command-line interface."""

import sys

from camrange._console import main

sys.exit(main())
