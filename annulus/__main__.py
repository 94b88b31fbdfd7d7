"""``python -m annulus``: the ``annulus`` command line (:func:`annulus.cli.main`)."""

import sys

from .cli import main

sys.exit(main())
