"""The README is a short user guide whose first commands are CI's, and no page links nowhere.

The docs site (mkdocs.yml) is built from docs/ with README.md as its front page and
CHANGELOG.md as its changelog; the gallery pages are generated from examples/*.py.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from _paths import ROOT

README = ROOT / "README.md"
MAX_README_LINES = 250

_FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
_INLINE_CODE = re.compile(r"`[^`\n]*`")
_LINK = re.compile(r"!?\[[^\]\n]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
_EXTERNAL = re.compile(r"^([a-z][a-z0-9+.-]*:|#)", re.I)

# pages the site generates at build time (docs/hooks.py, mkdocs-gallery), and their sources
_GENERATED = {
    "docs/index.md": "README.md",
    "docs/changelog.md": "CHANGELOG.md",
    "docs/generated/gallery/index.md": "examples/README.md",
}


def _bash_commands(text: str) -> list[str]:
    """The one-line commands of the ```bash blocks, in order."""
    blocks = re.findall(r"^```bash\n(.*?)^```", text, re.S | re.M)
    return [line for block in blocks for line in block.splitlines() if line.strip()]


def _ci_test_command() -> str:
    lines = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    commands = [line for line in lines if "python -m pytest" in line]
    assert len(commands) == 1, ".ci/run should run the test suite in exactly one line"
    return commands[0].strip()


def _relative_links(markdown: str) -> list[str]:
    text = _INLINE_CODE.sub("", _FENCE.sub("", markdown))
    targets = [m.group(1) for m in _LINK.finditer(text)]
    return [t.split("#", 1)[0] for t in targets if not _EXTERNAL.match(t)]


def _resolves(page: Path, target: str) -> bool:
    path = (page.parent / target).resolve()
    if path.exists():
        return True
    try:
        rel = path.relative_to(ROOT).as_posix()
    except ValueError:
        return False
    if rel in _GENERATED:
        return (ROOT / _GENERATED[rel]).exists()
    gallery = re.fullmatch(r"docs/generated/gallery/(\w+)\.md", rel)
    return bool(gallery) and (ROOT / "examples" / f"{gallery.group(1)}.py").exists()


def _pages() -> list[Path]:
    docs = sorted(p for p in (ROOT / "docs").rglob("*.md") if "generated" not in p.parts)
    return [README, ROOT / "CHANGELOG.md", ROOT / "examples" / "README.md", *docs]


def test_readme_is_short():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= MAX_README_LINES, f"README.md has {len(lines)} lines"


def test_readme_opens_with_the_main_job_and_ci_test_command():
    commands = _bash_commands(README.read_text(encoding="utf-8"))
    assert len(commands) >= 2
    main_job, test_command = commands[0], commands[1]
    assert test_command == _ci_test_command()
    # the main job installs the package the same way, then runs the quick study and its report
    install = test_command.split(' -e ".[test]"')[0]
    assert main_job.startswith(install + " -e . && ")
    assert "graspforce study --quick" in main_job and "graspforce report" in main_job


def test_readme_has_no_microsecond_figures():
    text = README.read_text(encoding="utf-8")
    assert not re.findall(r"\d\s*(µs|us)\b", text)


@pytest.mark.parametrize("page", _pages(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_relative_links_resolve(page):
    text = page.read_text(encoding="utf-8")
    broken = [t for t in _relative_links(text) if t and not _resolves(page, t)]
    assert not broken, f"{page.relative_to(ROOT)} links to missing files: {broken}"


def test_link_checker_sees_a_broken_link():
    page = ROOT / "docs" / "guide" / "getting-started.md"
    links = _relative_links(
        "[ok](../theory.md) [no](../nowhere.md) `[code](x.md)` [web](https://x.org)"
    )
    assert links == ["../theory.md", "../nowhere.md"]
    assert [_resolves(page, t) for t in links] == [True, False]
