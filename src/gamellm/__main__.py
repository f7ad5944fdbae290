"""`python -m gamellm` is the `gamellm` command."""

import sys

from gamellm.cli import main

if __name__ == "__main__":
    sys.exit(main())
