# The stop signals are handled before the (slow) imports: a Ctrl-C or SIGTERM while the
# command starts up ends it as one during the run does (130 / 143, no traceback).
import signal
import sys


def _early(signum: int, frame: object) -> None:
    sys.exit(143 if signum == signal.SIGTERM else 130)


signal.signal(signal.SIGTERM, _early)
signal.signal(signal.SIGINT, _early)

from hsagait.cli.app import main  # noqa: E402

main()
