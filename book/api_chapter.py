"""Write the book's API chapter (``book/api.md``) from the faces of the package.

The chapter documents, in the order of the paper, the face of each sub-package (the
names of its ``__init__``'s ``__all__``, with their docstrings) and the results module
of each chapter. ``python book/api_chapter.py`` rewrites the file; a test checks that
the committed chapter is what this script writes.
"""

from __future__ import annotations

import pkgutil
import sys
from pathlib import Path

#: (heading, module) in the order of the paper.
FACES = (
    ("The package", "ams"),
    ("Parameters, loads and figures of merit (Table 1, Eq. 9)", "ams.core"),
    ("Magnetic springs (Sec. 2)", "ams.springs"),
    ("The drivetrain (Sec. 3.1)", "ams.drivetrain"),
    ("The co-design OCP (Sec. 3.2-3.3)", "ams.ocp"),
    ("Operating points and one spring for an envelope (Sec. 3.4)", "ams.adaptive"),
    ("Convex sizing and the certified bound", "ams.convex"),
    ("The FE solver (Sec. 4)", "ams.fem"),
    ("The component design (Sec. 4.1-4.2)", "ams.fem.design"),
    ("The simulated rig (Sec. 5)", "ams.rig"),
    ("Your own machine", "ams.design"),
    ("Reproducibility: cache and scorecard", "ams.repro"),
    ("Figures", "ams.figures"),
)
INTRO = """# API reference

What a user calls is the face of each sub-package (`from ams.springs import SineSpring`),
listed first in each section below, in the order of the paper; the docstrings give each
quantity's unit and the paper's equation numbers. Behind each face, one module per
concept, shared inside its sub-package. The last section lists what each chapter of
this book reads: the results modules that compute and cache its numbers.
"""


def _block(module: str, exclude: list[str] | None = None) -> str:
    extra = f"\n   :exclude-members: {', '.join(exclude)}" if exclude else ""
    return f"```{{eval-rst}}\n.. automodule:: {module}\n   :members:{extra}\n```\n"


def _on_face(face: str, module: str) -> list[str]:
    """Names defined in ``module`` that its face re-exports (documented there, once)."""
    import importlib

    names = getattr(importlib.import_module(face), "__all__", [])
    defined = vars(importlib.import_module(module))
    return sorted(n for n in names if n in defined
                  and getattr(defined[n], "__module__", None) == module)


def _modules() -> list[str]:
    import ams

    return sorted(m.name for m in pkgutil.walk_packages(ams.__path__, "ams."))


def _behind(face: str, modules: list[str], faces: set[str]) -> list[str]:
    """The modules of a face's sub-package that are not faces themselves."""
    return [m for m in modules if m.rpartition(".")[0] == face and m not in faces
            and m != "ams.__main__" and not m.startswith("ams.results")]


def chapter() -> str:
    """The text of ``book/api.md``."""
    modules = _modules()
    faces = {f for _, f in FACES}
    parts = [INTRO]
    for heading, face in FACES:
        # the top face re-exports names of the sub-package faces: documented there
        block = _block(face) if face != "ams" else _block(face).replace("\n   :members:", "")
        parts.append(f"## {heading}\n\n{block}")
        behind = _behind(face, modules, faces)
        if behind:
            parts.append("Behind the face:\n\n" + "\n".join(
                _block(m, _on_face(face, m)) for m in behind))
    parts.append("## What each chapter reads\n\n" + "\n".join(
        _block(m) for m in modules if m.startswith("ams.results")))
    return "\n".join(parts)


if __name__ == "__main__":
    path = Path(__file__).resolve().parent / "api.md"
    path.write_text(chapter())
    print(f"wrote {path}", file=sys.stderr)
