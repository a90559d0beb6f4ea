"""Where things are: the repository, its case and figure folders, the LIGGGHTS templates and
the driver (DRYCONV_DRIVER overrides the built one)."""

import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CASES = os.path.join(ROOT, "cases")
FIGURES = os.path.join(ROOT, "postprocess", "figures")
TEMPLATES = os.path.join(ROOT, "cases", "templates")
BUILD = os.path.join(ROOT, "build")


def driver():
    """The dryconv driver: $DRYCONV_DRIVER, else build/dryconv of this checkout."""
    return os.environ.get("DRYCONV_DRIVER", os.path.join(BUILD, "dryconv"))
