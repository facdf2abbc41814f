"""``python -m fsapio``: the command line (:mod:`fsapio.cli`)."""

import sys

from fsapio.cli import main

sys.exit(main())
