"""`specialise`: a kernel's structure reads replaced by literal values."""

import numpy as np

from mrac_control.engine.specialise import specialise
from mrac_control.kernel import law_equations
from mrac_control.kernel.law_equations import LAW_LAYOUT, law_sizes
from mrac_control.kernel.layout import Layout, size

_L = LAW_LAYOUT.slots


def _theta(n, m, p, q):
    theta = np.zeros(len(LAW_LAYOUT.fields))
    theta[[_L.n, _L.m, _L.p, _L.q]] = n, m, p, q
    return theta


def test_the_specialised_sizes_are_the_tables_whatever_theta_holds():
    tables = {LAW_LAYOUT.name: {_L.n: 3, _L.m: 2, _L.p: 2, _L.q: 1}}
    special = specialise(law_sizes, tables)
    assert special is not law_sizes
    assert special.__code__ is law_sizes.__code__    # the same equation
    assert special(_theta(7, 5, 4, 0)) == (3, 2, 2, 1)
    assert law_sizes(_theta(7, 5, 4, 0)) == (7, 5, 4, 0)


def test_a_slot_left_out_of_the_tables_is_still_read_from_theta():
    special = specialise(law_sizes, {LAW_LAYOUT.name: {_L.n: 3}})
    assert special(_theta(7, 5, 4, 0)) == (3, 5, 4, 0)


def test_a_function_reading_another_layout_comes_back_unchanged():
    other = Layout("specialise_test_other", size("k"))
    assert specialise(law_sizes, {other.name: {0: 9}}) is law_sizes
    # a package function that reads no layout at all
    assert specialise(law_equations.gain_index,
                      {LAW_LAYOUT.name: {_L.n: 3}}) is law_equations.gain_index
