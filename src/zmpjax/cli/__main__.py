"""``python -m zmpjax.cli``: the ``zmpjax`` command."""

import sys

from zmpjax.cli import main

sys.exit(main())
