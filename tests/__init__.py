"""The course's tests: one package, so that helpers are imported by their absolute name
(``tests.support``, ``tests.autograder.grading_corpus``, ...) from the repository root, which
pyproject.toml's ``[tool.pytest.ini_options] pythonpath`` puts on ``sys.path``."""
