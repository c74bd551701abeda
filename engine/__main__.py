"""``python -m engine``: the JSON command line (engine/cli.py)."""
import sys

from engine.cli.main import main

sys.exit(main())
