import sys

from ground.view.cli import main

sys.exit(main())
