# the calibration runs are campaign runs on the calibration gradation, one per swept stiffness
use rule campaign_run as calibration_run with:
    input:
        specimen=lambda w: specimen_file(config["calibration"]["gradation"], w.seed),
    output:
        stages.CALIBRATION_RUN,
    log:
        stages.job_log("calibration"),
    benchmark:
        stages.job_benchmark("calibration")
    resources:
        mem_mb=job_mem_mb("calibration"),
        runtime=job_runtime("calibration"),
    params:
        config=stages.shear_slice(config),
        stiffness=lambda w: float(w.stiffness),
        normal_stress_kpa=lambda w: float(w.sigma),
        engine_version=ENGINE_VERSION,


rule calibrate:
    input:
        CALIBRATION_DATASET,
        calibration_runs(),
