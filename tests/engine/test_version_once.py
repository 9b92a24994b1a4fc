"""The package version is looked up in one place, `mrac_control._version`."""

from importlib import metadata

import mrac_control as mc
from mrac_control.engine import codegen
from mrac_control.twr.sweeps import fingerprint


def test_one_version_lookup():
    assert codegen._version is mc._version
    assert fingerprint._version is mc._version
    try:
        expected = metadata.version("mrac_control")
    except metadata.PackageNotFoundError:
        expected = "0+unknown"
    assert mc._version() == mc.__version__ == expected
