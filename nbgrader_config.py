"""nbgrader configuration of the course (read by every ``nbgrader`` command run from the repo root).

Layout (nbgrader's ``{nbgrader_step}/{student_id}/{assignment_id}``, rooted at this repository):

- ``solutions/<assignment>/``   nbgrader's *source* directory: instructor notebooks with solutions
  (``### BEGIN SOLUTION``), visible tests with points, hidden tests (``### BEGIN HIDDEN TESTS``).
- ``exercises/<assignment>/``   nbgrader's *release* directory: what learners open.  Regenerate it
  with ``python -m autograder release`` (deterministic; a test checks it is in step).
- ``submitted/``, ``autograded/``, ``feedback/``, ``gradebook.db``: working folders of a grading
  session, ignored by git.

Environment variables (all optional):

- ``ROTATIONS_DB_URL``        gradebook URL; default ``sqlite:///<class folder>/gradebook.db``.
  Use PostgreSQL (``postgresql://user@host/rotations``) when several graders work at once;
  SQLite on NFS loses grades (nbgrader #1854).
- ``ROTATIONS_CLASS``         the class folder, for a class kept outside the repository: it
  holds the ``gradebook.db``, ``submitted/``, ``autograded/`` and ``feedback/`` (what the class
  gradebook, ``autograder.grading.gradebook``, writes).  ``solutions/`` and ``exercises/``
  stay this repository's.  Default: the repository itself, so ``make lab``'s formgrader shows
  a class graded into it.  (``ROTATIONS_COURSE``, read by ``python -m autograder``, is the
  course checkout itself.)
- ``ROTATIONS_CELL_TIMEOUT``  seconds one cell may run at autograde time (default 30).
- ``ROTATIONS_NOTEBOOK_TIMEOUT``  seconds one notebook may run in total (default 300); cells
  still waiting when it is over are not run and score 0 (nbgrader alone has no such bound).
- ``ROTATIONS_NO_SANDBOX``    set to 1 to autograde without bubblewrap, like ``grade
  --no-sandbox`` (only for code you trust; every notebook is flagged ``unsandboxed``).
  Without it, autograde on a machine without bubblewrap stops with an install hint.
- ``ROTATIONS_EXCHANGE``, ``ROTATIONS_COURSE_ID``  nbgrader's exchange folder (default
  ``<repo>/.exchange``, git-ignored) and course id (default ``rotation-course``).
- ``ROTATIONS_HIDDEN_SEED``   the instructor's private seed from which the hidden test cases are
  drawn (for each student and each version of their code).  It is read by the grader process
  only; no student's kernel ever sees it.  ``python -m autograder grade --seed`` sets it.

One grader behind every button: ``nbgrader autograde`` and formgrader's Autograde button run
the course's judge (``autograder.nbgrader.preprocessors.SandboxedJudge``, in place of nbgrader's
``Execute``), the same function ``python -m autograder grade`` runs for each notebook: the
instructor's source notebook plans the probes in the grader process, the student's kernel runs
in a bubblewrap sandbox and answers them with plain data, the grader judges after the kernel is
gone.  nbgrader's own bookkeeping (``SaveAutoGrades``, late penalties, feedback, formgrader,
export) then works on those verdicts.  ``python -m autograder`` also loads this file for
``release`` (nbgrader ``generate_assignment``) with its own working folder and gradebook.
"""

import os
import sys

from nbconvert.preprocessors import CSSHTMLHeaderPreprocessor
from nbgrader.preprocessors import (
    AssignLatePenalties,
    CheckCellMetadata,
    ClearHiddenTests,
    ClearMarkScheme,
    ClearOutput,
    ClearSolutions,
    ComputeChecksums,
    DeduplicateIds,
    GetGrades,
    IncludeHeaderFooter,
    InstantiateTests,
    LimitOutput,
    LockCells,
    OverwriteKernelspec,
    SaveAutoGrades,
    SaveCells,
)

from autograder.nbgrader.preprocessors import (
    CanonicalReleaseMetadata,
    DropInstructorNotes,
    RepairCellMetadata,
    SandboxedJudge,
    TolerantNotebookExporter,
)

c = get_config()  # noqa: F821  (injected by traitlets' config loader)

ROOT = os.path.dirname(os.path.abspath(__file__))

# nbgrader creates a gradebook by running the ``alembic`` command, and kernels start as
# ``python``: make this environment's bin folder findable when nbgrader is started as
# ``.venv/bin/nbgrader`` without activating the environment.
_BIN = os.path.dirname(sys.executable)
if _BIN not in os.environ.get("PATH", "").split(os.pathsep):
    os.environ["PATH"] = _BIN + os.pathsep + os.environ.get("PATH", "")

# --- course directory -----------------------------------------------------------------------
# nbgrader's course root is the class folder: it holds the grading folders; solutions/ and
# exercises/ are always this repository's (relative to the root: nbgrader builds its paths by
# joining them to it).
if "ROTATIONS_COURSE_ROOT" in os.environ:
    raise RuntimeError(
        "ROTATIONS_COURSE_ROOT is now called ROTATIONS_CLASS (the class folder); "
        "set ROTATIONS_CLASS instead"
    )
CLASS_DIR = os.path.abspath(os.environ.get("ROTATIONS_CLASS") or ROOT)
c.CourseDirectory.root = CLASS_DIR
c.CourseDirectory.source_directory = os.path.relpath(os.path.join(ROOT, "solutions"), CLASS_DIR)
c.CourseDirectory.release_directory = os.path.relpath(os.path.join(ROOT, "exercises"), CLASS_DIR)
c.CourseDirectory.submitted_directory = "submitted"
c.CourseDirectory.autograded_directory = "autograded"
c.CourseDirectory.feedback_directory = "feedback"
c.CourseDirectory.db_url = os.environ.get(
    "ROTATIONS_DB_URL", "sqlite:///" + os.path.join(CLASS_DIR, "gradebook.db")
)
# Files of a source folder that are not part of an assignment.
c.CourseDirectory.ignore = [
    ".ipynb_checkpoints",
    "*.pyc",
    "__pycache__",
    "feedback",
    ".DS_Store",
    "*.db",
    "*.db-journal",
]

# --- exchange (nbgrader release_assignment / fetch / submit, the Assignment List panel) -------
# A class that hands out and collects work through nbgrader's exchange sets ROTATIONS_EXCHANGE to
# a folder every student can write to (nbgrader's docs: "Exchanging assignment files"). Without
# it the exchange is a git-ignored folder of this checkout, so the Assignment List panel of a
# self-study learner opens empty instead of reporting a missing /srv/nbgrader/exchange.
c.CourseDirectory.course_id = os.environ.get("ROTATIONS_COURSE_ID", "rotation-course")
c.Exchange.root = os.environ.get("ROTATIONS_EXCHANGE", os.path.join(ROOT, ".exchange"))
os.makedirs(c.Exchange.root, exist_ok=True)

# --- release (nbgrader generate_assignment) --------------------------------------------------
# nbgrader's default chain plus CanonicalReleaseMetadata, which drops editor state (kernel
# display names stay, widget state and execution timings go) so a release is byte-for-byte
# reproducible.  ClearSolutions and ClearOutput are in nbgrader's chain already.
c.ClearSolutions.code_stub = {"python": "# YOUR CODE HERE\nraise NotImplementedError()"}
c.ClearSolutions.text_stub = "YOUR ANSWER HERE"
c.GenerateAssignment.preprocessors = [
    IncludeHeaderFooter,
    InstantiateTests,
    LockCells,
    ClearSolutions,
    ClearOutput,
    CheckCellMetadata,
    ComputeChecksums,
    SaveCells,
    ClearHiddenTests,
    ClearMarkScheme,
    ComputeChecksums,
    CheckCellMetadata,
    CanonicalReleaseMetadata,
]

# --- autograde (nbgrader autograde, formgrader's Autograde button) ---------------------------
# Sanitising only has to leave a copy nbgrader can read (the judge grades the handed-in file
# and rebuilds every locked and test cell from the source, so nbgrader's OverwriteCells has
# nothing to do; its re-adding of deleted cells fails when an answer cell went with them).
# Then the course's judge in place of nbgrader's Execute: it grades the handed-in notebook in
# the sandbox and leaves the graded notebook, whose test cells SaveAutoGrades scores as the
# judge did. Nothing of the student's runs in this process.
c.Autograde.exporter_class = TolerantNotebookExporter
c.Autograde.sanitize_preprocessors = [
    RepairCellMetadata,
    ClearOutput,
    DeduplicateIds,
    OverwriteKernelspec,
    CheckCellMetadata,
]
c.SandboxedJudge.cell_timeout = int(os.environ.get("ROTATIONS_CELL_TIMEOUT", "30"))
c.SandboxedJudge.notebook_timeout = int(os.environ.get("ROTATIONS_NOTEBOOK_TIMEOUT", "300"))
c.Autograde.autograde_preprocessors = [
    SandboxedJudge,
    LimitOutput,
    SaveAutoGrades,
    AssignLatePenalties,
    CheckCellMetadata,
]

# --- feedback (nbgrader generate_feedback) ----------------------------------------------------
# The autograded notebook holds no hidden test code, inputs or probes (the judge shows the
# visible part of each test cell and its verdict); the cell with the judge's flags is for the
# instructor only.
c.GenerateFeedback.preprocessors = [
    GetGrades,
    DropInstructorNotes,
    CSSHTMLHeaderPreprocessor,
]
