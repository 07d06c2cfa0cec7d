"""The installed package finds its data: editable here, and a built wheel carries models/ and sdf/."""

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from pipeline.paths import models_dir, resolve_url, sdf_dir

ROOT = Path(__file__).resolve().parents[1]


def test_package_urls_resolve():
    assert resolve_url("package://grasp_transfer_sdf/dlr_hit_2.sdf") == sdf_dir() / "dlr_hit_2.sdf"
    assert resolve_url("package://grasp_transfer_models/scenarios/default.yaml").is_file()
    assert (models_dir() / "package.xml").is_file()


@pytest.mark.slow
def test_wheel_carries_models_and_sdf(tmp_path):
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(ROOT),
        ],
        check=True,
        timeout=300,
    )
    (wheel,) = tmp_path.glob("grasp_transfer-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for needed in (
        "pipeline/models/package.xml",
        "pipeline/models/hands/dlr_hit_2.yaml",
        "pipeline/models/scenes/workcell.dmd.yaml",
        "pipeline/sdf/package.xml",
        "pipeline/sdf/dlr_hit_2.sdf",
        "pipeline/cli.py",
    ):
        assert needed in names, needed
    entry = next(n for n in names if n.endswith("entry_points.txt"))
    assert "grasp-transfer = pipeline.cli:main" in zipfile.ZipFile(wheel).read(entry).decode()


def test_docker_installs_through_the_makefiles_script():
    """No Docker engine runs here: check that the image's one install step is the Makefile's script."""
    dockerfile = (ROOT / "Dockerfile").read_text()
    makefile = (ROOT / "Makefile").read_text()
    runs = [line for line in dockerfile.splitlines() if line.startswith("RUN ")]
    assert runs == ["RUN bash scripts/image.sh"]
    image = (ROOT / "scripts" / "image.sh").read_text()
    assert "bash scripts/setup.sh" in image and 'EXTRAS="${EXTRAS:-batch}"' in image
    assert re.search(r"^setup:\n\t.*bash scripts/setup\.sh", makefile, re.M)
    # A Debian base whose own Python the docker-check can rebuild from Debian's packages.
    assert re.search(r"^FROM debian:[a-z]+-slim$", dockerfile, re.M)
    assert re.search(r"^docker-check:", makefile, re.M)
    assert 'ENTRYPOINT ["grasp-transfer"]' in dockerfile and "EXPOSE 7000" in dockerfile


def test_ci_calls_the_readme_test_command():
    assert "make test" in (ROOT / ".ci" / "run").read_text()
    assert "make test" in (ROOT / "README.md").read_text()


def test_constraints_pin_every_dependency_within_its_declared_range():
    """constraints.txt (the versions the README's figures were measured with) pins each dependency
    pyproject.toml declares, runtime and extras, at a version that the declaration allows: a bound
    raised in pyproject.toml without a new lock fails here, not in a user's pip."""
    import tomllib

    from packaging.requirements import Requirement
    from packaging.utils import canonicalize_name

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = list(project["dependencies"]) + [r for extra in project["optional-dependencies"].values() for r in extra]
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, version = line.split("==")
            pins[canonicalize_name(name)] = version.strip()
    assert len(pins) > 50
    for text in declared:
        req = Requirement(text)
        if canonicalize_name(req.name) == "grasp-transfer":
            continue  # the package's own extras (dev includes batch)
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} is not pinned in constraints.txt (make lock)"
        assert req.specifier.contains(pins[name], prereleases=True), (req.name, str(req.specifier), pins[name])
