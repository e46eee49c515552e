"""What grading produces for people to read, from the results and the class gradebook:
:mod:`.grades` (what ``grade`` writes into OUT: ``grades.csv``, the pass rates, the summaries,
the histogram and the log), :mod:`.class_report` (``python -m autograder report``: who passed
each task and the mistakes the others made) and :mod:`.export` (``python -m autograder
export``: the gradebook as a CSV an LMS imports)."""
