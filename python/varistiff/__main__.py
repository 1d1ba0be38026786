import sys

from varistiff.cli import main

sys.exit(main())
