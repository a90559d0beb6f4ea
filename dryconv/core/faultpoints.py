"""Named moments at which the fault campaign (dryconv/studies/faults.py) kills a case: when
DRYCONV_KILL_AT names the moment reached, the process SIGKILLs itself there, as a node that
dies would. Unset (always, outside the campaign and its tests) it costs one dictionary look-up."""

import os
import signal


def reach(moment):
    if os.environ.get("DRYCONV_KILL_AT") == moment:
        os.kill(os.getpid(), signal.SIGKILL)
