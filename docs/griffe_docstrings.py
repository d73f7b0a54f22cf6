"""A griffe extension for the API reference (mkdocs.yml, mkdocstrings `extensions`).

It reads graspforce's docstring dialect as the parsers expect it, when the docstrings are
loaded (the sources keep their text):

* Sphinx roles (:func:`solve`, :class:`Grasp`, :meth:`~Solution.check`) become inline code
  (`solve`, `Grasp`, `check`), which Markdown would otherwise show as raw text.
* In numpydoc sections (Parameters / Attributes / Other Parameters, underlined by dashes) an
  entry is written ``name : description`` on one line, its continuation indented; numpydoc
  reads the text after the colon as a type. The description moves to the next line,
  indented, where numpydoc reads a description.
"""

from __future__ import annotations

import re

import griffe

# :role:`target` or :role:`~a.b.target` (the tilde shows the last name only, as Sphinx does)
_ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|attr|data|obj|exc|const):`(~?)([^`]+)`")
_SECTION = re.compile(r"^(\s*)(Parameters|Attributes|Other Parameters)\n\1-{3,}\n", re.M)
_ENTRY = re.compile(r"^(\s*)([A-Za-z_*][\w*]*(?:, [A-Za-z_*][\w*]*)*) : (.+)$")
_HEADER = re.compile(r"^\s*-{3,}\s*$")


def _plain(match: re.Match) -> str:
    short, target = match.groups()
    return f"`{target.rsplit('.', 1)[-1] if short else target}`"


def _entries_as_numpydoc(text: str) -> str:
    lines = text.split("\n")
    out, indent, in_section = [], None, False
    for i, line in enumerate(lines):
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if _HEADER.match(nxt) and line.strip():  # a section header: which one?
            in_section = line.strip() in ("Parameters", "Attributes", "Other Parameters")
            indent = len(line) - len(line.lstrip())
            out.append(line)
            continue
        entry = _ENTRY.match(line) if in_section else None
        if entry and len(entry.group(1)) == indent:
            lead, names, description = entry.groups()
            out.extend([f"{lead}{names}", f"{lead}    {description}"])
        else:
            out.append(line)
    return "\n".join(out)


class NumpydocDialect(griffe.Extension):
    def on_instance(self, *, obj, **kwargs) -> None:
        if obj.docstring is None:
            return
        text = _ROLE.sub(_plain, obj.docstring.value)
        if _SECTION.search(text):
            text = _entries_as_numpydoc(text)
        obj.docstring.value = text
