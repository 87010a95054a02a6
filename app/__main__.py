"""``python -m noisefx`` runs the same command line as the ``noisefx`` script."""

import sys

from noisefx.cli.main import main

sys.exit(main())
