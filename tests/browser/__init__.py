"""Browser tests (issue 5): the course in a real JupyterLab, driven in a real Chromium."""
