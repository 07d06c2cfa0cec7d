"""python -m pipeline.objects: rebuilds the bundled objects (pipeline.objects.build)."""

import sys

from pipeline.objects.build import main

sys.exit(main())
