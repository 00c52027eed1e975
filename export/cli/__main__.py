"""``python -m export.cli``: the same as the ``geargen`` script."""
import sys

from export.cli import main

sys.exit(main())
