"""``python -m bevel_taichi`` runs the CLI."""

import sys

from .cli import main

sys.exit(main())
