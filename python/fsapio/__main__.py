"""``python -m fsapio``: the command line (``fsapio.cli``)."""

import sys

try:
    from fsapio.cli import main
except KeyboardInterrupt:  # Ctrl-C while numpy, scipy and the extension load
    print("fsapio: interrupted by SIGINT; no partial result folder is left", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
