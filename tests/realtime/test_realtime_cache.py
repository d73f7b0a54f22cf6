"""numba cache stamps of the compiled modules follow the files they link (numba_cache)."""

from __future__ import annotations

from numba.core import caching

from graspforce import numba_cache as cache
from graspforce.realtime import batch_setup, kernel
from graspforce.solvers import _ipm_kernel


def test_compiled_caches_are_stamped_with_their_callees():
    # own file + kernel, cones, _cholesky; own + cones, _cholesky; own + _cholesky
    for fn, n_files in (
        (batch_setup.solve_chunk, 4),
        (kernel.solve_one, 3),
        (_ipm_kernel.newton_loop, 2),
    ):
        loc = fn._cache._impl._locator
        assert isinstance(loc, cache._DependentStamp)
        assert len(loc.get_source_stamp()) == n_files


def test_a_changed_dependency_changes_the_stamp(tmp_path):
    main, dep = tmp_path / "caller.py", tmp_path / "callee.py"
    main.write_text("x = 1\n")
    dep.write_text("y = 1\n")
    assert cache.depends_on(str(main), str(dep))
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    ours = next(c for c in impl._locator_classes if c.__name__ == "DependentInTreeCacheLocator")

    def f():
        return 0

    loc = ours.from_function(f, str(main))
    before = loc.get_source_stamp()
    dep.write_text("y = 2  # the callee changed, the caller did not\n")
    assert loc.get_source_stamp() != before
    assert loc.get_source_stamp()[0] == before[0]  # the caller's own hash is unchanged
    assert ours.from_function(f, str(tmp_path / "other.py")) is None  # not registered
