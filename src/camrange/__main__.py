"""``python -m camrange``: the command-line interface."""

import sys

from camrange._console import main

sys.exit(main())
