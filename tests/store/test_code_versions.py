"""The code versions change exactly when behaviour can: on a copy of the package, a comment
or docstring edit leaves them as they are; a code edit, a template data edit or an edit to
what writes the specimen and run files changes them."""

import ast
import shutil
from pathlib import Path

import pytest

from rockshear.store.provenance import (
    ENGINE_FILES,
    analysis_version,
    engine_version,
    packing_version,
)

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "rockshear"


@pytest.fixture
def package(tmp_path):
    copy = tmp_path / "rockshear"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_the_copy_has_the_versions_of_the_package(package):
    assert engine_version(package) == engine_version()
    assert analysis_version(package) == analysis_version()


def test_comment_and_docstring_edits_leave_the_engine_version(package):
    before = engine_version(package)
    engine = package / "dem" / "contact.py"
    engine.write_text("# a new comment\n" + engine.read_text() + "\n# and one at the end\n")
    _edit(package / "protocol" / "specimen.py", '"""Specimen generation:', '"""Specimens:')
    _edit(package / "protocol" / "direct_shear.py", '    """', '    """Reworded. ')
    assert engine_version(package) == before


def test_a_code_edit_in_the_engine_or_the_protocol_changes_the_engine_version(package):
    before = engine_version(package)
    _edit(package / "protocol" / "specimen.py", "BOX_SIZE_RULE = 7.0", "BOX_SIZE_RULE = 7.5")
    assert engine_version(package) != before


def test_a_template_data_edit_changes_the_engine_version(package):
    before = engine_version(package)
    templates = package / "protocol" / "data" / "clump_templates.yaml"
    templates.write_text(templates.read_text() + "\nextra: [[0.0, 0.0, 0.0, 1.0]]\n")
    assert engine_version(package) != before


def test_analysis_edits_change_the_analysis_version_only(package):
    engine, analysis = engine_version(package), analysis_version(package)
    _edit(package / "figures" / "curves.py", "def colour(k, n):", "def colour(k, n, unused=0):")
    assert analysis_version(package) != analysis
    assert engine_version(package) == engine


def test_a_new_module_in_an_analysis_folder_changes_the_analysis_version(package):
    analysis = analysis_version(package)
    (package / "analysis" / "extra.py").write_text("VALUE = 1\n")
    assert analysis_version(package) != analysis


def test_an_edit_to_what_writes_a_run_file_changes_the_engine_version(package):
    before = engine_version(package)
    _edit(package / "store" / "io.py", '"shear strain reached"', '"shear strain attained"')
    assert engine_version(package) != before


def test_reporting_and_table_writing_leave_the_engine_version(package):
    before = engine_version(package)
    _edit(package / "runs.py", "self.every = 0.5 if self.tty else every", "self.every = 1.0")
    _edit(package / "store" / "io.py", 'float_format="%.6g"', 'float_format="%.7g"')
    assert engine_version(package) == before


def test_every_definition_left_out_of_the_engine_version_exists():
    """A renamed one would count again (safe); a stale name would be noise in the list."""
    for name, skipped in ENGINE_FILES.items():
        tree = ast.parse((PACKAGE / name).read_text())
        defined = {getattr(node, "name", None) for node in tree.body}
        assert set(skipped) <= defined, name


def test_the_bench_packing_version_follows_the_engine_and_the_placement_only(package):
    """The cached bench packings stay valid through edits to the specimen preparation and
    the test protocol, and are rebuilt after an edit to the engine or the placement."""
    before = packing_version(package)
    assert before == packing_version()
    _edit(package / "protocol" / "specimen.py", "BOX_SIZE_RULE = 7.0", "BOX_SIZE_RULE = 7.5")
    assert packing_version(package) == before
    _edit(package / "protocol" / "packing.py", "3.0 * gap", "3.5 * gap")
    placement = packing_version(package)
    assert placement != before
    _edit(
        package / "dem" / "neighbours.py",
        "min(max(c, 0), n_cells - 1)",
        "max(min(c, n_cells - 1), 0)",
    )
    assert packing_version(package) != placement


def test_how_the_bench_times_and_reports_leaves_the_packing_version(package):
    """The timing and the report run on the packing; they do not build it."""
    before = packing_version(package)
    bench = package / "bench" / "benchmark.py"
    _edit(bench, "times.append(time.perf_counter() - start)", "times.append(0.0)")
    _edit(bench, "peak memory         ", "peak RSS            ")
    assert packing_version(package) == before
    _edit(bench, "sim.set_gravity((0.0, 0.0, -4 * 9.81))", "sim.set_gravity((0.0, 0.0, -5 * 9.81))")
    assert packing_version(package) != before  # the deposition builds it
