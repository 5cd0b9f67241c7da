"""``python -m benchmarks`` is the ``waiter`` command."""

import sys

from .cli import main

sys.exit(main())
