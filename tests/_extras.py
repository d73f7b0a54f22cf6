"""The optional packages some tests need, and how a test says so (test helper).

graspforce runs on its core dependencies alone; many tests also check it against, or through,
a package from one of its extras. With only the core installed the suite still collects and
runs everything else, and skips each test that needs a missing package with a reason naming
the package and the extra that installs it.

A test that needs one says so in one of three ways:

- a marker (``@pytest.mark.cvxpy``, ``mujoco``, ``browser``; a module-wide ``pytestmark`` when
  every test needs it): conftest.py skips the test when ``missing(marker)`` names something.
  The module imports the package with ``optional(name)``, which is the module when installed
  and otherwise a stand-in that *fails* on first use, so a test that uses the package without
  carrying its marker errors with a message saying so (it is never skipped silently);
- ``require(name)`` inside the test, for packages without a marker (plotly, distributed,
  scikit-learn): ``pytest.importorskip`` with the extra in the reason; ``skip_unless(name)``
  is the same as a mark, for one parameter set;
- ``given``/``settings``/``st`` from here in place of hypothesis's: the property tests are
  skipped, the rest of the module runs, when hypothesis is not installed.
"""

from __future__ import annotations

import functools
import importlib
import importlib.util
from types import ModuleType

import pytest

#: package -> the pip extra that installs it
EXTRA_OF = {
    "cvxpy": "test",
    "hypothesis": "test",
    "mujoco": "mujoco",
    "plotly": "html",
    "markdown_it": "html",
    "selenium": "browser",
    "distributed": "dask",
    "dask": "dask",
    "sklearn": "learn",
}

#: marker -> the packages its tests import
MARKER_PACKAGES = {
    "cvxpy": ("cvxpy",),
    "mujoco": ("mujoco",),
    "browser": ("selenium", "plotly", "markdown_it"),
}


def installed(package: str) -> bool:
    """Whether ``package`` can be imported (looked up, not imported: collection stays fast)."""
    return importlib.util.find_spec(package) is not None


def _reason(package: str) -> str:
    return f"needs {package} (pip install 'graspforce[{EXTRA_OF[package]}]')"


def _chromium_missing() -> str | None:
    from _browser import CHROMIUM, DRIVER

    if CHROMIUM is None or DRIVER is None:
        return "needs chromium and chromedriver (apt-get install chromium chromium-driver)"
    return None


@functools.cache
def missing(marker: str) -> str | None:
    """Why the tests carrying ``marker`` cannot run here, or None when they can."""
    for package in MARKER_PACKAGES.get(marker, ()):
        if not installed(package):
            return _reason(package)
    return _chromium_missing() if marker == "browser" else None


def require(package: str) -> ModuleType:
    """``package`` imported, or the calling test skipped naming its extra."""
    return pytest.importorskip(package, reason=_reason(package.split(".")[0]))


def skip_unless(package: str) -> pytest.MarkDecorator:
    """A skipif mark naming the extra, for one parameter set (``pytest.param(..., marks=)``)."""
    return pytest.mark.skipif(not installed(package), reason=_reason(package))


class _Absent:
    """Stands in for a package that is not installed; any use fails and says why."""

    def __init__(self, package: str, marker: str):
        self._package, self._marker = package, marker

    def __getattr__(self, attr: str):
        raise RuntimeError(
            f"{self._package} is not installed and this test uses it ({self._package}.{attr}) "
            f"without the marker @pytest.mark.{self._marker}, which skips it here"
        )


def optional(package: str, marker: str | None = None) -> ModuleType | _Absent:
    """``package`` when installed, else a stand-in that fails on use (see the docstring)."""
    if installed(package):
        return importlib.import_module(package)
    return _Absent(package, marker or package)


# -- hypothesis, or stand-ins that skip the property tests ----------------------------------
if installed("hypothesis"):
    from hypothesis import given, settings
    from hypothesis import strategies as st
else:

    class _AnyStrategy:
        """Absorbs module-level strategy building (st.lists(...).filter(...), @st.composite)."""

        def __getattr__(self, attr: str) -> _AnyStrategy:
            return self

        def __call__(self, *args, **kwargs) -> _AnyStrategy:
            return self

    st = _AnyStrategy()

    def settings(*args, **kwargs):
        return lambda test: test

    def given(*args, **kwargs):
        """The property test replaced by one without arguments that skips (no fixtures)."""

        def skipped(test):
            @pytest.mark.skip(reason=_reason("hypothesis"))
            def stand_in():
                pass

            stand_in.__name__, stand_in.__qualname__ = test.__name__, test.__qualname__
            stand_in.__doc__, stand_in.__module__ = test.__doc__, test.__module__
            return stand_in

        return skipped
