"""The fused loop's choice of compiled or python code, by its rules."""

import types

import pytest

from mrac_control.engine.response import compiled_module
from mrac_control.twr.batch import fused


def _code(jit):
    return types.SimpleNamespace(jit=jit, module=lambda use_jit: use_jit)


def test_auto_follows_the_code_and_a_name_is_obeyed():
    assert compiled_module(_code(True), "auto") is True
    assert compiled_module(_code(False), "auto") is False
    assert compiled_module(_code(True), "generated") is False
    assert compiled_module(_code(False), "generated") is False
    assert compiled_module(_code(True), "compiled") is True
    assert fused.FUSED_ENGINES == ("auto", "python", "generated", "compiled")


def test_compiled_needs_code_that_compiles(monkeypatch):
    from mrac_control.kernel import jit as _jit
    monkeypatch.setattr(_jit, "NUMBA", True)
    with pytest.raises(ImportError, match="^engine: 'compiled' needs a loop "
                                          "of kernel blocks"):
        compiled_module(_code(False), "compiled")
    monkeypatch.setattr(_jit, "NUMBA", False)
    with pytest.raises(ImportError, match=r"^engine: 'compiled' needs numba"):
        compiled_module(_code(False), "compiled")
