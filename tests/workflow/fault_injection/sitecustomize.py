"""Test-only fault injection for the workflow tests (keep-going, cluster retries).

Put this folder on PYTHONPATH and set ROCKSHEAR_INJECT_FAILURE to comma-separated strings:
every shear run whose output path contains one of them fails on purpose. Python imports
this file at start-up, before the rule script; production code knows nothing of it.
"""

import os

_MARKERS = [m for m in os.environ.get("ROCKSHEAR_INJECT_FAILURE", "").split(",") if m]

if _MARKERS:
    import rockshear.runs

    _run_direct_shear = rockshear.runs.run_direct_shear

    def _failing_run_direct_shear(
        config, specimen_path, normal_stress_kpa, stiffness, output, *args, **kwargs
    ):
        if any(marker in str(output) for marker in _MARKERS):
            raise RuntimeError(f"injected failure for {output} (ROCKSHEAR_INJECT_FAILURE)")
        return _run_direct_shear(
            config, specimen_path, normal_stress_kpa, stiffness, output, *args, **kwargs
        )

    rockshear.runs.run_direct_shear = _failing_run_direct_shear
