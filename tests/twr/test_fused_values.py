"""The fused loop's choice of compiled or python code, by its rules."""

import types

import pytest

from mrac_control.twr.batch import fused


def _code(jit):
    return types.SimpleNamespace(jit=jit, module=lambda use_jit: use_jit)


def test_jit_none_follows_the_code_and_a_bool_is_obeyed():
    assert fused._module(_code(True), None) is True
    assert fused._module(_code(False), None) is False
    assert fused._module(_code(True), False) is False
    assert fused._module(_code(True), True) is True
    assert fused.DRIVERS == ("direct", "input_output_response")


def test_bad_jit_values():
    with pytest.raises(TypeError, match="^jit: expected None or a bool, got str"):
        fused._module(_code(True), "yes")
    with pytest.raises(TypeError, match="^jit: expected None or a bool, got int"):
        fused._module(_code(True), 1)
    with pytest.raises(ImportError, match="^jit: True needs numba"):
        fused._module(_code(False), True)
