"""``python -m curveflow``: the ``curveflow`` command."""

import sys

from curveflow.cli import main

sys.exit(main())
