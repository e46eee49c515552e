"""The grader's side of grading: judge, sandbox, pipeline, reports.

The student's kernel only computes (:mod:`autograder.kernel`); everything that decides a score
runs here, in the grader's processes: :mod:`.source` (what the instructor's notebooks say),
:mod:`.submission` (a submitted notebook, read safely), :mod:`.judge` (plan the probes, judge
the outcomes), :mod:`.assemble` (the notebook to run), :mod:`.sandbox` (the kernel's bubblewrap
jail), :mod:`.execute` (run the cells, bounded), :mod:`.integrity` (static analysis),
:mod:`.notebook` (one student's notebook, all of that in order), :mod:`.feedback` (the notebook
as graded), :mod:`.intake` (who handed in what), :mod:`.workers` and
:mod:`.pipeline` (``python -m autograder grade``), :mod:`.check` (``check``).
"""
