"""Where the project's data lives, and the one place that teaches Drake's Parser our package:// URLs.

models/ (hand, arm, scene and object descriptions, demonstrations) and sdf/ (the SDF files) are the
packages ``grasp_transfer_models`` and ``grasp_transfer_sdf``. In a source checkout or an editable
install they sit beside pipeline/; in a wheel or the Docker image they are shipped inside pipeline/
as package data. Drake's own model package (``drake_models``) is downloaded by Drake on first use,
unless the environment variable DRAKE_MODELS_DIR points at a local copy of it.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

from pydrake.multibody.parsing import PackageMap, Parser

from pipeline.errors import UserError

_PACKAGE_ROOT = Path(__file__).resolve().parent

MODELS_PACKAGE = "grasp_transfer_models"
SDF_PACKAGE = "grasp_transfer_sdf"


def _data_dir(name: str) -> Path:
    for candidate in (_PACKAGE_ROOT / name, _PACKAGE_ROOT.parent / name):
        if (candidate / "package.xml").is_file():
            return candidate
    raise UserError(f"cannot find the '{name}' folder of the installation (looked beside {_PACKAGE_ROOT})")


@functools.cache
def models_dir() -> Path:
    """Returns the folder of the grasp_transfer_models package (models/)."""
    return _data_dir("models")


@functools.cache
def sdf_dir() -> Path:
    """Returns the folder of the grasp_transfer_sdf package (sdf/)."""
    return _data_dir("sdf")


def configure_package_map(package_map) -> None:
    """Adds the project's packages to a pydrake PackageMap and applies DRAKE_MODELS_DIR.

    Every Parser the project makes goes through here, so a package:// URL means the same thing
    everywhere.
    """
    for name, folder in ((MODELS_PACKAGE, models_dir()), (SDF_PACKAGE, sdf_dir())):
        if not package_map.Contains(name):
            package_map.AddPackageXml(str(folder / "package.xml"))
    local = os.environ.get("DRAKE_MODELS_DIR")
    if local:
        xml = Path(local) / "package.xml"
        if not xml.is_file():
            raise UserError(f"DRAKE_MODELS_DIR={local} has no package.xml")
        if package_map.Contains("drake_models"):
            package_map.Remove("drake_models")
        package_map.AddPackageXml(str(xml))


@functools.cache
def _package_map():
    package_map = PackageMap()
    configure_package_map(package_map)
    return package_map


def resolve_url(url: str) -> Path:
    """Returns the local file a package:// (or file://) URL or plain path names; raises UserError."""
    if url.startswith("package://") or url.startswith("file://"):
        try:
            path = Path(_package_map().ResolveUrl(url))
        except Exception as e:  # Drake raises RuntimeError with a multi-line message.
            raise UserError(f"cannot resolve {url}: {str(e).splitlines()[0]}") from None
    else:
        path = Path(url)
    if not path.is_file():
        raise UserError(f"file not found: {url}")
    return path


def make_parser(plant):
    """Returns a pydrake Parser for `plant` whose package map knows the project's packages."""
    parser = Parser(plant)
    configure_package_map(parser.package_map())
    return parser
