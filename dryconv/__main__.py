"""`python3 -m dryconv COMMAND ...`: see dryconv/cli.py."""

import sys

from dryconv.cli import main

sys.exit(main())
