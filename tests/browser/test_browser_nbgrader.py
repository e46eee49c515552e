"""Flow 3 of the browser tests: the nbgrader JupyterLab extension is installed, enabled, and quiet.

In a fresh JupyterLab: the Nbgrader menu offers the assignment list, the course list and the
formgrader; the formgrader opens and lists the course's assignments (the folders of
``solutions/``, from the repository's ``nbgrader_config.py``); the assignment list opens; a
notebook shows the Validate button and the Create Assignment side panel. Over all of it, the
browser console shows no error, the page no uncaught exception and the network no failed
request that mentions nbgrader or one of its endpoints.
"""

from __future__ import annotations

import re

import pytest

pytestmark = pytest.mark.browser

EXERCISE = "exercises/00-rotation-matrices/00-rotation-matrices.ipynb"
MENU = "Nbgrader"
MENU_ITEMS = ("Assignment List", "Course List", "Formgrader", "Create assignment")
#: The JupyterLab plugins of @jupyter/nbgrader, as their activation messages name them.
PLUGINS = (
    "assignment-list",
    "course-list",
    "formgrader",
    "create_assignment",
    "validate-assignment",
)
#: Words of nbgrader's name, extension and server endpoints (/formgrader, /assignments,
#: /courses, /nbgrader_version, /assignments/validate).
NBGRADER_WORDS = re.compile(r"nbgrader|formgrader|assignment|courses|validate", re.I)


def test_nbgrader_extension_loads_without_errors(lab):
    root = lab.server.root
    assignments = sorted(
        p.name for p in (root / "solutions").iterdir() if p.is_dir() and any(p.glob("*.ipynb"))
    )
    assert assignments, "solutions/ holds no assignment"

    lab.open_lab()
    assert MENU in lab.menu_bar(), f"no {MENU} menu in the menu bar: {lab.menu_bar()}"
    items = lab.menu_labels(MENU)
    missing = [label for label in MENU_ITEMS if label not in items]
    lab.menu(MENU)
    lab.screenshot("01-menu")
    lab.page.keyboard.press("Escape")
    assert not missing, f"the {MENU} menu lacks {missing}: it has {items}"

    # The formgrader (an iframe tab) lists the course's assignments.
    lab.menu(MENU, "Formgrader")
    formgrader = lab.page.frame_locator("iframe[src*='formgrader']")
    for name in assignments:
        formgrader.locator("table").get_by_text(name, exact=True).wait_for()
    lab.screenshot("02-formgrader")

    # The assignment list opens and shows its three sections.
    lab.menu(MENU, "Assignment List")
    for section in ("Released assignments", "Downloaded assignments", "Submitted assignments"):
        lab.page.get_by_text(section, exact=True).first.wait_for()
    lab.page.get_by_text("There are no assignments to fetch").first.wait_for()
    lab.screenshot("03-assignment-list")
    for complaint in ("Error fetching courses", "exchange directory does not exist"):
        assert lab.page.get_by_text(complaint).count() == 0, (
            f"the Assignment List says {complaint!r}: nbgrader_config.py's exchange is not set up"
        )

    # A notebook opened from the file browser has the Validate button and Create Assignment.
    lab.open_in_file_browser(EXERCISE)
    lab.validate_button().wait_for()
    lab.page.locator(".lm-TabBar-tab", has_text="Create Assignment").first.wait_for()
    lab.screenshot("04-notebook-validate-button")

    said = [text for _, text in lab.console if "activated" in text]
    inactive = [p for p in PLUGINS if not any(p in text for text in said)]
    assert not inactive, f"nbgrader plugins that did not report activation: {inactive}"
    problems = [p for p in lab.problems() if NBGRADER_WORDS.search(p)]
    assert not problems, "nbgrader errors in the browser:\n" + "\n".join(problems)
    assert not lab.page_errors, "uncaught exceptions in the page:\n" + "\n".join(lab.page_errors)
