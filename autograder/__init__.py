"""autograder: checks that diagnose mistakes (``autograder.checks``) and the course's nbgrader
tooling (``python -m autograder release | check | grade``).

It depends on the reference package ``rotations``, never the other way round. Keep this module
light: every test cell imports ``autograder.checks`` and nbgrader_config.py imports
``autograder.nbgrader.preprocessors``, so nothing heavy (nbgrader, the CLI) is imported here.
"""
