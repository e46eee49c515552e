"""The course inside nbgrader: everything that speaks nbgrader's language.

- :mod:`.preprocessors`: the steps ``nbgrader_config.py`` puts into nbgrader's own chains (the
  sandboxed judge of ``nbgrader autograde`` and formgrader's Autograde button, the release's
  canonical metadata, the feedback without the instructor's notes);
- :mod:`.release`: nbgrader's ``generate_assignment`` in a throwaway working course (what
  ``python -m autograder release`` copies into ``exercises/`` and what the class gradebook
  records of an assignment);
- :mod:`.exchange`: the exchange classes of a classroom (a submission private to its student,
  collection checked against the submission's owner);
- :mod:`.api`: nbgrader's configuration of the course re-rooted at a working folder, and an
  in-process ``NbGraderAPI``.

Kept light: ``nbgrader_config.py`` imports :mod:`.preprocessors` for every nbgrader command.
"""
