"""`python3 -m dryconv case ...` (make case): parse and check the command line first (no
numpy needed, so --help and bad values are answered anywhere), then run the case."""

import os
import sys

from dryconv.case.args import parse_line
from dryconv.core import params as P
from dryconv.core.errors import CaseError
from dryconv.run import launcher


def main(argv):
    """Exit status 0 when the case finished, 2 on an error (one message)."""
    try:
        case, opts, cases_dir, name, how = parse_line(argv)
        # the runner's command lines start ranks under it (kept out of the case's parameters)
        os.environ[launcher.ENVIRONMENT] = how
        from dryconv.case.runner import run_case   # numpy and the LIGGGHTS chain from here on
        run_case(case, opts, cases_dir, name)
        return 0
    except (CaseError, P.ParameterError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
