"""``python -m onsite``: the command line."""

from onsite.cli import main

main()
