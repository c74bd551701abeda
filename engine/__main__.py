"""``python -m engine``: the JSON command line (engine/cli.py)."""
import sys

from .cli import main

sys.exit(main())
