"""``python -m tlp_env.cli``: the ``tlp`` command."""

import sys

try:  # Ctrl-C while the command's libraries load: one line, no traceback
    from . import main
except KeyboardInterrupt:
    print("tlp: interrupted: nothing was written", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
