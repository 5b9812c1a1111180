"""`import stairdog` works without the compiled extension; `stairdog.VecEnv` re-exports it when it
is there and otherwise fails with a message saying how to build it."""

from __future__ import annotations

import sys
import types

import pytest

import stairdog


@pytest.fixture
def fresh(monkeypatch):
    monkeypatch.delitem(vars(stairdog), "VecEnv", raising=False)  # forget a cached import
    return monkeypatch


def test_vecenv_without_the_extension_is_a_clear_import_error(fresh):
    fresh.setitem(sys.modules, "stairdog._native", None)  # makes the import fail, built or not
    with pytest.raises(ImportError, match=r"pip install -e '\.\[train\]'"):
        from stairdog import VecEnv  # noqa: F401
    with pytest.raises(ImportError, match="stairdog._native"):
        stairdog.VecEnv  # noqa: B018


def test_vecenv_is_the_extensions_class(fresh):
    native = types.ModuleType("stairdog._native")

    class VecEnv:  # stand-in for the pyo3 class
        pass

    native.VecEnv = VecEnv
    fresh.setitem(sys.modules, "stairdog._native", native)
    from stairdog import VecEnv as got

    assert got is VecEnv


def test_pure_python_modules_import_without_the_extension(fresh):
    fresh.setitem(sys.modules, "stairdog._native", None)
    import stairdog.config
    import stairdog.runs

    assert stairdog.config.PpoCfg().gamma == 0.99
    with pytest.raises(AttributeError):
        stairdog.no_such_thing  # noqa: B018
