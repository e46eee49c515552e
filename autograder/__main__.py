"""``python -m autograder``: release, self-check and grade the course's exercises."""

from .cli import main

raise SystemExit(main())
