"""``python -m engine``: the JSON command line (:mod:`engine.cli`)."""
import sys

from engine.cli import main

sys.exit(main())
