"""Start-up of a grading kernel (installed as ``sitecustomize`` of the kernel's library).

A kernel in the sandbox cannot see the course checkout: the reference package ``rotations``,
the checks ``autograder.checks`` and ``solutions/`` are simply not there. A kernel run without
a sandbox (``--no-sandbox``, or nbgrader's autograde on a machine without bubblewrap) runs with
the grader's file system, so that a notebook importing the reference would score there what it
cannot score in the sandbox. This start-up makes the two alike; it is fairness, not security
(code that wants to can undo it, and the row is flagged ``unsandboxed``):

- the environment variable ``ROTATIONS_KERNEL_HIDE`` names the folders to hide (the grader sets
  it for a kernel without a sandbox only, and it is removed from the kernel's environment);
- import finders and ``sys.path`` entries that lead into them are removed (the editable install
  of the course maps ``rotations`` and ``autograder`` to the checkout);
- opening or listing a path inside them fails as in the sandbox ("No such file or directory"),
  through an audit hook; the kernel's own Python environment, this library and the working
  folder stay visible even when they lie inside a hidden folder.

In every grading kernel, sandboxed or not, the debugger (``debugpy``) is kept out: ipykernel
imports it at start-up only to offer debugging, which nobody does in a grading kernel, and each
student's kernel would pay for the import.
"""

import os
import sys

HIDE_ENV = "ROTATIONS_KERNEL_HIDE"


def _inside(path, roots):
    return any(path == r or path.startswith(r.rstrip(os.sep) + os.sep) for r in roots)


def _install(hidden):
    here = os.path.dirname(os.path.realpath(__file__))
    allowed = [os.path.realpath(p) for p in (sys.prefix, sys.base_prefix, here, os.getcwd())]
    if os.environ.get("TMPDIR"):  # the kernel's private temporary folder (never all of /tmp)
        allowed.append(os.path.realpath(os.environ["TMPDIR"]))

    def hidden_path(path):
        real = os.path.realpath(path)
        return _inside(real, hidden) and not _inside(real, allowed)

    def leads_inside(finder):
        module = sys.modules.get(getattr(finder, "__module__", "") or "")
        mapping = getattr(module, "MAPPING", None)
        if isinstance(mapping, dict):
            return any(isinstance(p, str) and hidden_path(p) for p in mapping.values())
        return False

    sys.meta_path[:] = [f for f in sys.meta_path if not leads_inside(f)]
    sys.path_hooks[:] = [h for h in sys.path_hooks if not leads_inside(h)]
    sys.path[:] = [p for p in sys.path if not (p and hidden_path(p))]
    sys.path_importer_cache.clear()

    busy = []

    def audit(event, args):
        if busy or event not in ("open", "os.listdir", "os.scandir"):
            return
        path = args[0] if args else None
        if isinstance(path, bytes):
            path = os.fsdecode(path)
        if not isinstance(path, str) or not path:
            return
        busy.append(1)
        try:
            blocked = hidden_path(os.path.join(os.getcwd(), path))
        finally:
            busy.pop()
        if blocked:
            raise FileNotFoundError(2, "No such file or directory", path)

    sys.addaudithook(audit)


def main():
    sys.modules.setdefault("debugpy", None)  # ipykernel then starts without its debugger
    text = os.environ.pop(HIDE_ENV, "")
    hidden = [os.path.realpath(p) for p in text.split(os.pathsep) if p]
    if hidden:
        _install(hidden)


if __name__ == "sitecustomize":  # as the kernel's start-up, not when imported by the grader
    main()
