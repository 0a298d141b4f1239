"""The compiled-loop cache folder (issue 10, item 14): private, read-only-tolerant, no eviction.

Nothing here compiles: generating and importing a loop module only decorates its function
(numba compiles on the first call).
"""

from __future__ import annotations

import os
import time

import pytest

from telecrane.controllers.smc import smc_step_nb
from telecrane.simulation import loop_cache as sim


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """No cached loops in this process; the temp folder and user cache under tmp_path."""
    monkeypatch.setattr(sim, "_LOOPS", {})
    monkeypatch.setattr(sim, "_WARNED", set())
    monkeypatch.delenv("TELECRANE_CACHE_DIR", raising=False)
    monkeypatch.setattr(sim.tempfile, "gettempdir", lambda: str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    return tmp_path


def test_fallback_is_a_private_per_user_folder(fresh, monkeypatch):
    blocked = fresh / "a-file"
    blocked.write_text("not a folder")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))  # the user cache cannot be made
    directory, writable = sim._loop_dir()
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    assert directory == fresh / "tmp" / f"telecrane-loops-{uid}" and writable
    assert directory.stat().st_mode & 0o777 == 0o700


def test_a_folder_others_can_write_is_never_used(fresh, monkeypatch):
    blocked = fresh / "a-file"
    blocked.write_text("x")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    planted = fresh / "tmp" / f"telecrane-loops-{uid}"
    planted.mkdir()
    planted.chmod(0o777)  # what another local user could have prepared
    assert sim._loop_dir() == (None, False)
    with pytest.warns(RuntimeWarning, match="cache is skipped"):
        assert sim.compiled_loop(smc_step_nb) is None


def test_a_valid_read_only_cache_is_used_and_a_stale_one_warns(fresh, monkeypatch):
    cache = fresh / "cache"
    monkeypatch.setenv("TELECRANE_CACHE_DIR", str(cache))
    assert sim.compiled_loop(smc_step_nb) is not None  # writes the loop module
    (loop_file,) = cache.glob("loop_*.py")
    monkeypatch.setattr(sim, "_LOOPS", {})
    monkeypatch.setattr(sim, "_writable", lambda c: False)  # as if the folder were read-only
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert sim.compiled_loop(smc_step_nb) is not None
    loop_file.write_text("# an older version's loop\n")
    monkeypatch.setattr(sim, "_LOOPS", {})
    with pytest.warns(RuntimeWarning, match="read-only and holds no loop of this version"):
        assert sim.compiled_loop(smc_step_nb) is None


def test_loops_of_another_installed_version_are_not_evicted(fresh, monkeypatch):
    cache = fresh / "cache"
    cache.mkdir()
    monkeypatch.setenv("TELECRANE_CACHE_DIR", str(cache))
    prefix = "loop_telecrane_controllers_smc__smc_step_nb_"
    other = cache / f"{prefix}0123456789abcdef.py"
    other.write_text("# the loop of another installed version, in use\n")
    old = cache / f"{prefix}fedcba9876543210.py"
    old.write_text("# a loop nobody used for a year\n")
    year_ago = time.time() - 365 * 86400
    os.utime(old, (year_ago, year_ago))
    assert sim.compiled_loop(smc_step_nb) is not None
    assert other.exists() and not old.exists()


def test_a_limited_step_gets_a_module_level_loop_around_its_inner_step(fresh, monkeypatch):
    # the limited step is a closure numba cannot cache: the generated module writes it out
    from telecrane.controllers.limits import limited_step_for

    cache = fresh / "cache"
    monkeypatch.setenv("TELECRANE_CACHE_DIR", str(cache))
    limited = limited_step_for(smc_step_nb)
    loop = sim.compiled_loop(limited)
    assert loop is not None and sim.compiled_loop(limited) is loop
    (path,) = cache.glob("loop_limited_*.py")
    text = path.read_text()
    assert "from telecrane.controllers.smc import smc_step_nb as inner_fn" in text
    assert "apply_limits_nb(params, state, u_out)" in text
    plain = sim.compiled_loop(smc_step_nb)  # the unlimited loop is another module
    assert plain is not None and plain is not loop
    assert len(list(cache.glob("loop_*.py"))) == 2

    # a limited step around an inner step without a module-level name: the uncached fallback
    import numba

    @numba.njit
    def local_step(params, state, k, t, x, u_out, info_out):  # pragma: no cover
        pass

    assert sim.compiled_loop(limited_step_for(local_step)) is None
