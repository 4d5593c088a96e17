import sys

from sfdpo_sumo.cli import main

sys.exit(main())
