"""MkDocs hooks of the docs site (mkdocs.yml `hooks:`).

* The front page is README.md and the changelog CHANGELOG.md, both from the repository's root:
  they are added as generated pages, with the README's links into `docs/` made relative to
  the site (`docs/theory.md` -> `theory.md`), so GitHub and the site show one text.
* A usage line such as "[--out DIR] [--verify]" in an example's docstring would be a
  Markdown reference link: on gallery pages "] [" outside code is escaped.
* The gallery (mkdocs-gallery) runs every example in the build process: an example that ends
  with `raise SystemExit(main())` must not end the build. Status 0 is a normal end; any
  other status is an error of that example (the gallery reports it and the strict build fails).
  The example also gets its `__file__` and `__doc__`, as when run by `python examples/NAME.py`.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]
# a Markdown link or image target that starts with docs/ (relative to the repository root)
_DOCS_LINK = re.compile(r"(\]\()docs/")


def _front_page_markdown() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    text = _DOCS_LINK.sub(r"\1", text)
    return text.replace("](CHANGELOG.md)", "](changelog.md)")


def on_files(files, config):
    files.append(File.generated(config, "index.md", content=_front_page_markdown()))
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    files.append(File.generated(config, "changelog.md", content=changelog))
    return files


# "[--out DIR] [--verify]" in a usage line is a Markdown reference link to "--verify"
_REFERENCE_LINK = re.compile(r"\] \[")


def _usage_brackets_as_text(markdown: str) -> str:
    """Escape "] [" outside code (fenced or indented) in a gallery page, so usage lines stay
    text, not links."""
    lines, in_fence = [], False
    for line in markdown.split("\n"):
        if line.lstrip().startswith(("```", "~~~")):
            in_fence = not in_fence
        elif not in_fence and "`" not in line and not line.startswith(("    ", "\t")):
            line = _REFERENCE_LINK.sub(r"] \\[", line)
        lines.append(line)
    return "\n".join(lines)


def on_page_markdown(markdown, page, config, files):
    if page.file.src_uri.startswith("generated/gallery/"):
        return _usage_brackets_as_text(markdown)
    return markdown


def _exit_status_is_an_ending() -> None:
    """Make mkdocs-gallery treat SystemExit(0) as the end of an example, not of the build."""
    from mkdocs_gallery import gen_single

    class _ExecOnce(gen_single._exec_once):
        def __call__(self):
            # the gallery runs the code in a fresh __main__ without __file__ (examples use it
            # to find their data) and without the docstring it shows as text (argparse
            # descriptions read it); sys.argv[0] is the example's path at this point
            namespace = self.fake_main.__dict__
            namespace.setdefault("__file__", sys.argv[0])
            if not namespace.get("__doc__"):
                namespace["__doc__"] = ast.get_docstring(ast.parse(Path(sys.argv[0]).read_bytes()))
            try:
                super().__call__()
            except SystemExit as ending:
                if ending.code not in (None, 0):
                    raise RuntimeError(f"the example exited with status {ending.code}") from None

    gen_single._exec_once = _ExecOnce


_exit_status_is_an_ending()
