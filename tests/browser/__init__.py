"""Browser tests: the course in a real JupyterLab, driven in a real Chromium."""
