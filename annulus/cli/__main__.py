"""``python -m annulus.cli``: the ``annulus`` command."""

import sys

from . import main

sys.exit(main())
