"""A sweep's fingerprint: what its checkpoint belongs to."""

import numpy as np

from mrac_control import twr
from mrac_control._package import package_version
from mrac_control.twr.sweeps.fingerprint import (digest, grid_description,
                                                 seed_description,
                                                 sweep_fingerprint)


class _Plain:
    """An object with the default repr (it holds a memory address)."""


def test_a_digest_sees_every_entry_and_no_address():
    big = np.arange(5000.0)
    other = big.copy()
    other[2500] += 1e-9                     # numpy would print '...' there
    assert digest(big) != digest(other)
    assert digest(big) == digest(np.arange(5000.0))
    assert digest(0.1 + 0.2) != digest(0.3)   # every digit (floatmode unique)
    assert digest([_Plain()]) == digest([_Plain()])
    assert len(digest(1)) == 12 and int(digest(1), 16) >= 0


def _fingerprint(**changes):
    args = dict(kind="sweep", rows=[{"dx_a": 0.5}, {"dx_a": -0.5}],
                base=twr.paper_scenario(), controller="mrac", horizon=3.0,
                band=0.05, rtol=1e-9, atol=1e-11, gain_bound="auto",
                max_steps=10_000, sampler={"grid": {"dx_a": [0.5, -0.5]}},
                bounds=None)
    args.update(changes)
    return sweep_fingerprint(**args)


def test_the_fingerprint_names_what_determines_the_rows():
    fp = _fingerprint()
    assert fp["kind"] == "sweep" and fp["grid"] == {"dx_a": [0.5, -0.5]}
    assert fp["runs"].startswith("2 runs, digest ")
    name = twr.paper_scenario().name
    assert fp["base"].startswith(f"{name!r}, digest ")
    assert (fp["controller"], fp["horizon"], fp["band"]) == ("mrac", 3.0, 0.05)
    assert (fp["rtol"], fp["atol"]) == (1e-9, 1e-11)
    assert (fp["gain_bound"], fp["max_steps"]) == ("auto", 10_000.0)
    assert fp["bounds"] == {} and fp["version"] == package_version()
    assert _fingerprint(bounds={"y": 2, "x": 1})["bounds"] == {"x": 1.0,
                                                                "y": 2.0}


def test_each_thing_that_changes_the_rows_changes_the_fingerprint():
    fp = _fingerprint()
    for change, key in [
            (dict(rows=[{"dx_a": 0.5}, {"dx_a": -0.25}]), "runs"),
            (dict(rows=[{"dx_a": 0.5}]), "runs"),
            (dict(base=twr.paper_scenario().replace(gamma_x=2.0)), "base"),
            (dict(controller="kanayama"), "controller"),
            (dict(horizon=4.0), "horizon"), (dict(band=0.02), "band"),
            (dict(rtol=1e-6), "rtol"), (dict(atol=1e-9), "atol"),
            (dict(gain_bound=50.0), "gain_bound"),
            (dict(max_steps=500), "max_steps"),
            (dict(bounds={"x": 1.0}), "bounds")]:
        other = _fingerprint(**change)
        assert [k for k in fp if fp[k] != other[k]] == [key], change


def test_grids_and_seeds_are_described_readably():
    assert grid_description({"dx_a": [1, 2]}) == {"dx_a": [1, 2]}
    long = grid_description({"dx_a": list(range(9))})["dx_a"]
    assert long.startswith("9 values, digest ")
    assert grid_description([{"dx_a": 1}] * 3) == "3 rows"
    assert seed_description(7) == 7 and seed_description(np.int64(7)) == 7
    assert seed_description(None).startswith("None (fresh entropy")
    assert seed_description(True) == "bool"
    assert seed_description(np.random.default_rng(0)) == "Generator"
