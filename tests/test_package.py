"""The package version is looked up in one place, `package_version`."""

from importlib import metadata

import mrac_control as mc
from mrac_control._package import package_version
from mrac_control.engine import codegen
from mrac_control.twr.sweeps import fingerprint


def test_one_version_lookup():
    assert codegen.package_version is package_version
    assert fingerprint.package_version is package_version
    try:
        expected = metadata.version("mrac_control")
    except metadata.PackageNotFoundError:
        expected = "0+unknown"
    assert package_version() == mc.__version__ == expected
