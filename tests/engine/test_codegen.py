"""Where generated code is cached: the environment, the fallback."""

import pathlib
import tempfile

from mrac_control.engine import codegen


def test_cache_dir_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("MRAC_CONTROL_CACHE", str(tmp_path / "cache"))
    assert codegen.cache_dir() == tmp_path / "cache"
    assert (tmp_path / "cache").is_dir()
    assert not (tmp_path / "cache" / ".write-test").exists()


def test_cache_dir_falls_back_to_the_temporary_folder(monkeypatch, tmp_path):
    # a path below a file cannot be created: the temporary folder is used
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("MRAC_CONTROL_CACHE", str(blocker / "cache"))
    expected = pathlib.Path(tempfile.gettempdir()) / "mrac_control_cache"
    assert codegen.cache_dir() == expected
    assert expected.is_dir()


def test_default_cache_dir_is_under_the_home_folder(monkeypatch, tmp_path):
    monkeypatch.delenv("MRAC_CONTROL_CACHE", raising=False)
    monkeypatch.setattr(pathlib.Path, "home", lambda: tmp_path)
    assert codegen.cache_dir() == tmp_path / ".cache" / "mrac_control"
    assert codegen.CACHE_MAX_AGE == 30.0


def test_eviction_runs_once_per_folder(monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(codegen, "evict_old_entries", calls.append)
    monkeypatch.setattr(codegen, "_EVICTED", set())
    codegen._evict_once(tmp_path)
    codegen._evict_once(tmp_path)
    codegen._evict_once(tmp_path / "other")
    assert calls == [tmp_path, tmp_path / "other"]
