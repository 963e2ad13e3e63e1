"""``python -m lookreach`` = the ``lookreach`` command."""

import sys

from lookreach.cli import main

sys.exit(main())
