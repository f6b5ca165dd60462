import sys

from pbrlang.cli import main

sys.exit(main())
