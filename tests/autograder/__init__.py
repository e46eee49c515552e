"""Tests of the grader (autograder/) and the helpers that build the classes they grade."""
