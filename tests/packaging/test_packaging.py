"""What a user installing the project meets: the metadata, the extras, the wheel's contents
and entry points, the shipped laboratory reference, the generated config README and the
workflow catalog file."""

import re
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest
import yaml
from packaging.requirements import Requirement
from packaging.version import Version

from rockshear.analysis import lab
from rockshear.pipeline import config_docs

ROOT = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
PROJECT = PYPROJECT["project"]


def _requirements(names):
    return {Requirement(r).name: Requirement(r) for r in names}


def test_license_is_an_spdx_expression_with_its_file():
    assert PROJECT["license"] == "MIT"
    assert PROJECT["license-files"] == ["LICENSE"]
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    assert PROJECT["authors"] and PROJECT["classifiers"] and PROJECT["urls"]
    assert not any(c.startswith("License ::") for c in PROJECT["classifiers"])  # SPDX instead


def test_numba_has_an_upper_bound_that_admits_the_installed_version():
    import numba

    numba_req = _requirements(PROJECT["dependencies"])["numba"]
    assert any(spec.operator == "<" for spec in numba_req.specifier)
    assert numba_req.specifier.contains(numba.__version__)


def test_slurm_extra_brings_the_executor_plugin():
    slurm = _requirements(PROJECT["optional-dependencies"]["slurm"])
    assert "snakemake-executor-plugin-slurm" in slurm and "snakemake" in slurm


def test_snakefile_min_version_agrees_with_the_extras():
    wanted = re.search(r'min_version\("([\d.]+)"\)', (ROOT / "Snakefile").read_text()).group(1)
    for extra in ("workflow", "test", "slurm"):
        snakemake = _requirements(PROJECT["optional-dependencies"][extra])["snakemake"]
        lowest = min(Version(s.version) for s in snakemake.specifier if s.operator == ">=")
        assert lowest == Version(wanted), extra


def test_constraints_pin_every_dependency_the_project_names():
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line and not line.startswith("#"):
            name, version = line.split("==")
            pins[name.lower().replace("_", "-")] = version
    names = PROJECT["dependencies"] + PROJECT["optional-dependencies"]["test"]
    for name, requirement in _requirements(names).items():
        assert name.lower() in pins, name
        assert requirement.specifier.contains(pins[name.lower()]), (name, pins[name.lower()])


def test_the_study_reference_ships_inside_the_package():
    shipped = lab.STUDY_REFERENCE
    assert shipped.read_bytes() == (ROOT / "resources/lab/study_2014.yaml").read_bytes()
    # the config's default path, read where no checkout is: the package's copy
    assert lab.study_reference_path("resources/lab/study_2014.yaml").exists()
    assert set(lab.read_study_reference().envelopes["gradation"]) == {"A", "B", "C"}


def test_config_readme_is_generated_from_the_current_schema():
    readme = (ROOT / "config" / "README.md").read_text()
    assert readme == config_docs.render(), (
        "config/README.md is out of date: python -m rockshear.pipeline.config_docs "
        "> config/README.md"
    )
    for key in ("test.snapshot_strains", "figures.displacement_strains", "campaign.replicates"):
        assert f"`{key}`" in readme


def test_workflow_catalog_file_describes_the_usage():
    catalog = yaml.safe_load((ROOT / ".snakemake-workflow-catalog.yml").read_text())
    usage = catalog["usage"]
    assert usage["report"] is True
    assert usage["software-stack-deployment"]["conda"] is True
    assert "config/small.yaml" in usage["mandatory-flags"]["desc"]
    assert (ROOT / "workflow" / "schemas" / "config.schema.yaml").is_file()  # link resolves


@pytest.mark.slow
def test_built_wheel_ships_data_files_license_and_entry_point(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", str(ROOT), "-w", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert "license" not in result.stderr.lower()  # no setuptools license deprecation
    (wheel,) = tmp_path.glob("rockshear-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        entry_points = next(n for n in names if n.endswith("entry_points.txt"))
        scripts = archive.read(entry_points).decode()
    for data in (
        "rockshear/analysis/data/study_2014.yaml",
        "rockshear/pipeline/data/config.schema.yaml",
        "rockshear/protocol/data/clump_templates.yaml",
        "rockshear/reading.py",
    ):
        assert data in names, data
    assert any(n.endswith("licenses/LICENSE") for n in names)
    assert re.search(r"^rockshear = rockshear\.cli:main$", scripts, re.MULTILINE)
