"""Each stage's config slice and path templates: the one place that says what a specimen,
a run, a dataset depends on and where it lives.

A slice holds only what the stage's output depends on (no stress list, no checkpoint
setting) and is canonical: keys sorted at every level, numbers in one form (``integer`` keys
of the schema as int, every other number as float), so that ``1e8`` and ``100000000.0``, or
``{d_max, d_min}`` and ``{d_min, d_max}``, give the same slice and Snakemake reruns nothing.
The rules (common.smk), the rule scripts, runs.py, resources.py and makespan.py all use it.
"""

import re

from .config import schema

# --- paths ---------------------------------------------------------------------------------
SPECIMEN = "results/specimens/{gradation}/seed{seed}.nc"
CAMPAIGN_RUN = "results/runs/campaign/{gradation}/{sigma}kPa/seed{seed}.nc"
CALIBRATION_RUN = "results/runs/calibration/k{stiffness}/{sigma}kPa/seed{seed}.nc"
CAMPAIGN_DATASET = "results/datasets/campaign.nc"
CALIBRATION_DATASET = "results/datasets/calibration.nc"
CAMPAIGN_VTK = "results/vtk/campaign/{gradation}/{sigma}kPa/seed{seed}"
SELECTED_STIFFNESS = "results/calibration/selected.yaml"
PREPARATION_SPECIMEN = "results/preparation/{method}/specimens/{gradation}/seed{seed}.nc"
PREPARATION_RUN = "results/preparation/{method}/runs/{gradation}/{sigma}kPa/seed{seed}.nc"
PREPARATION_TABLE = "results/tables/preparation_study.csv"
DENSITY_SPECIMEN = "results/preparation_calibration/specimens/rho{density}/seed{seed}.nc"
DENSITY_RUN = "results/preparation_calibration/runs/rho{density}/seed{seed}.nc"
DENSITY_TABLE = "results/tables/preparation_calibration.csv"
CALIBRATED_DENSITY = "results/calibration/preparation.yaml"
LIMIT_SPECIMEN = "results/limits/{limit}/{gradation}/seed{seed}.nc"
LIMITS_TABLE = "results/tables/material_limits.csv"
LIMITS = ("loosest", "densest")
PREPARATION_FIGURE = "results/figures/preparation_study.png"


# the simulation jobs: kind -> (output template, folder of its log and benchmark); the rules
# name their log and benchmark by kind, resources.py and makespan.py read them back by it
JOBS = {
    "specimen": (SPECIMEN, "specimen"),
    "campaign": (CAMPAIGN_RUN, "campaign"),
    "calibration": (CALIBRATION_RUN, "calibration"),
    "preparation_specimen": (PREPARATION_SPECIMEN, "preparation"),
    "preparation_run": (PREPARATION_RUN, "preparation"),
    "density_specimen": (DENSITY_SPECIMEN, "preparation_calibration/specimens"),
    "density_run": (DENSITY_RUN, "preparation_calibration/runs"),
    "limit_specimen": (LIMIT_SPECIMEN, "limits"),
}
SPECIMEN_JOBS = ("specimen", "preparation_specimen", "density_specimen", "limit_specimen")
RUN_JOBS = ("campaign", "calibration", "preparation_run", "density_run")

# the jobs that gather simulations (benchmarks/<name>.tsv, literal in the rules) and the
# kinds they gather
GATHERS = {
    "aggregate/campaign": ("campaign",),
    "aggregate/calibration": ("calibration", "campaign"),  # campaign: the shared runs
    "studies/preparation_study": ("preparation_run",),
    "studies/calibrate_preparation": ("density_run",),
    "studies/material_limits": ("limit_specimen", "campaign"),
}


def log_path(template, stage):
    """logs/<stage>/... for an output template under results/<folder>/."""
    return "logs/" + stage + "/" + _tail(template) + ".log"


def benchmark_path(template, stage):
    """benchmarks/<stage>/... for an output template under results/<folder>/."""
    return "benchmarks/" + stage + "/" + _tail(template) + ".tsv"


def job_log(kind):
    return log_path(*JOBS[kind])


def job_benchmark(kind):
    return benchmark_path(*JOBS[kind])


def template_wildcards(template, path):
    """{wildcard: value} of ``path`` read by ``template`` (values without '/'), or None."""
    pattern = "".join(
        f"(?P<{part[1:-1]}>[^/]+)" if part.startswith("{") else re.escape(part)
        for part in re.split(r"(\{[a-z_]+\})", template)
    )
    match = re.fullmatch(pattern, str(path))
    return match.groupdict() if match else None


def template_glob(template):
    """A glob pattern of the paths of ``template`` (each wildcard as '*')."""
    return re.sub(r"\{[a-z_]+\}", "*", template)


def _tail(template):
    """The wildcard part of a path template: campaign/{gradation}/... -> {gradation}/..."""
    parts = template.removesuffix(".nc").split("/")
    first = next(k for k, p in enumerate(parts) if "{" in p)
    return "/".join(parts[first:])


def stiffness_label(value):
    """1e8 -> '1e8', 5e7 -> '5e7', 2.5e8 -> '2.5e8' (readable folder names)."""
    mantissa, exponent = f"{float(value):e}".split("e")
    return f"{float(mantissa):g}e{int(exponent)}"


def stress_label(value):
    return f"{float(value):g}"


def replicate_count(config, gradation):
    """campaign.replicates: one number for every gradation, or one per gradation."""
    replicates = config["campaign"]["replicates"]
    return int(replicates[gradation] if isinstance(replicates, dict) else replicates)


def replicate_seeds(config, gradation):
    return list(range(1, replicate_count(config, gradation) + 1))


def specimen_path(gradation, seed):
    return SPECIMEN.format(gradation=gradation, seed=seed)


def campaign_run_path(gradation, sigma, seed):
    return CAMPAIGN_RUN.format(gradation=gradation, sigma=stress_label(sigma), seed=seed)


def calibration_run_path(stiffness, sigma, seed):
    return CALIBRATION_RUN.format(
        stiffness=stiffness_label(stiffness), sigma=stress_label(sigma), seed=seed
    )


def campaign_runs(config):
    """[(labels, path)] of the campaign runs; labels as the dataset's coordinates."""
    return [
        (
            {"gradation": g, "normal_stress": float(stress_label(s)), "replicate": seed},
            campaign_run_path(g, s, seed),
        )
        for g in config["campaign"]["gradations"]
        for s in config["test"]["normal_stresses_kpa"]
        for seed in replicate_seeds(config, g)
    ]


def calibration_seeds(config):
    """calibration.replicates, or by default the calibration gradation's campaign count."""
    count = config["calibration"].get("replicates")
    if count is None:
        count = replicate_count(config, config["calibration"]["gradation"])
    return list(range(1, int(count) + 1))


def _shared_with_campaign(config, stiffness, seed):
    """Whether a calibration run is a campaign run: same gradation, stiffness and seed (the
    same specimen, slice and parameters, so it is run once)."""
    gradation = config["calibration"]["gradation"]
    campaign_stiffness = config["campaign"]["stiffness"]
    return (
        campaign_stiffness != "calibrated"
        and gradation in config["campaign"]["gradations"]
        and float(stiffness_label(stiffness)) == float(stiffness_label(campaign_stiffness))
        and seed in replicate_seeds(config, gradation)
    )


def calibration_runs(config):
    """[(labels, path)] of the calibration runs (stiffness as its folder label reads); a run
    the campaign makes too is the campaign's file."""
    gradation = config["calibration"]["gradation"]
    return [
        (
            {
                "stiffness": float(stiffness_label(k)),
                "normal_stress": float(stress_label(s)),
                "replicate": seed,
            },
            campaign_run_path(gradation, s, seed)
            if _shared_with_campaign(config, k, seed)
            else calibration_run_path(k, s, seed),
        )
        for k in config["calibration"]["stiffnesses"]
        for s in config["test"]["normal_stresses_kpa"]
        for seed in calibration_seeds(config)
    ]


def campaign_vtk_folders(config):
    return [
        CAMPAIGN_VTK.format(gradation=g, sigma=stress_label(s), seed=seed)
        for g in config["campaign"]["gradations"]
        for s in config["test"]["normal_stresses_kpa"]
        for seed in replicate_seeds(config, g)
    ]


def all_specimens(config):
    seeds = {g: set(replicate_seeds(config, g)) for g in config["campaign"]["gradations"]}
    calibration = config["calibration"]["gradation"]
    seeds[calibration] = seeds.get(calibration, set()) | set(calibration_seeds(config))
    return [specimen_path(g, s) for g in sorted(seeds) for s in sorted(seeds[g])]


def preparation_runs(config):
    """[(labels, path)] of the preparation study: methods x gradations x stresses x seeds."""
    study = config["preparation_study"]
    return [
        (
            {
                "method": m,
                "gradation": g,
                "normal_stress_kpa": float(stress_label(s)),
                "replicate": seed,
            },
            PREPARATION_RUN.format(method=m, gradation=g, sigma=stress_label(s), seed=seed),
        )
        for m in study["methods"]
        for g in study["gradations"]
        for s in study["normal_stresses_kpa"]
        for seed in range(1, study["replicates"] + 1)
    ]


# --- slices --------------------------------------------------------------------------------
RUNTIME_TEST_KEYS = ("normal_stresses_kpa", "checkpoint_minutes", "strict_quality")
# engine settings that change how fast a run goes, not its results: left out of the slices
RUNTIME_ENGINE_KEYS = ("threads",)


def canonical(value, node=None):
    """Keys sorted recursively; numbers as int where the schema says integer, else float."""
    node = node or {}
    if isinstance(value, dict):
        properties = node.get("properties", {})
        extra = node.get("additionalProperties")
        extra = extra if isinstance(extra, dict) else {}
        return {k: canonical(value[k], properties.get(k, extra)) for k in sorted(value)}
    if isinstance(value, (list, tuple)):
        items = node.get("items", {})
        return [canonical(v, items) for v in value]
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        types = node.get("type", "number")
        types = types if isinstance(types, list) else [types]
        if "integer" in types and float(value).is_integer():
            return int(value)
        return float(value)
    return value


def _section(config, name):
    return canonical(config[name], schema()["properties"][name])


def _engine(config):
    """The engine section without its runtime keys (a thread count reruns nothing)."""
    engine = {k: v for k, v in config["engine"].items() if k not in RUNTIME_ENGINE_KEYS}
    return canonical(engine, schema()["properties"]["engine"])


# the runs' time-step settings (protocol/time_step.py), which no specimen depends on
RUN_TIME_STEP_KEYS = ("time_step_safety", "soft_contact_time_step_safety", "soft_contact_stiffness")


def specimen_slice(config, gradation):
    """What a specimen depends on: its gradation, the specimen recipe (its own time-step
    safety included), the templates, the contact law and the engine settings but the runs'
    time-step safety."""
    gradations = canonical({gradation: config["gradations"][gradation]}, _gradations_schema())
    engine = {k: v for k, v in _engine(config).items() if k not in RUN_TIME_STEP_KEYS}
    return {
        "contact": _section(config, "contact"),
        "engine": engine,
        "gradation": gradations,
        "specimen": _section(config, "specimen"),
        "templates": _section(config, "templates"),
    }


def preparation_specimen_slice(config, method, gradation):
    """A specimen slice with ``specimen.method`` set to ``method``."""
    part = specimen_slice(config, gradation)
    part["specimen"] = {**part["specimen"], "method": method}
    return part


def density_label(value):
    return f"{float(value):g}"


def density_specimen_slice(config, density):
    """A specimen slice of the preparation calibration: its gradation, method and density."""
    sweep = config["preparation_calibration"]
    part = specimen_slice(config, sweep["gradation"])
    part["specimen"] = {
        **part["specimen"],
        "dry_density": float(density),
        "method": sweep["method"],
    }
    return part


def density_runs(config):
    """[(labels {dry_density, replicate}, run path)] of the preparation calibration."""
    sweep = config["preparation_calibration"]
    return [
        (
            {"dry_density": float(density_label(rho)), "replicate": seed},
            DENSITY_RUN.format(density=density_label(rho), seed=seed),
        )
        for rho in sweep["dry_densities"]
        for seed in range(1, sweep["replicates"] + 1)
    ]


def nominal_dry_density(config):
    """The dry density to plan with (kg/m3): the number given, or with "calibrated" the
    study's default (the calibrated value is known only once its sweep has run)."""
    value = config["specimen"]["dry_density"]
    return (
        float(schema()["properties"]["specimen"]["properties"]["dry_density"]["default"])
        if value == "calibrated"
        else float(value)
    )


def limit_specimen_slice(config, limit, gradation):
    """The specimen slice of a porosity limit of the clump set (Salot et al. 2009 judge a
    target against them): ``loosest`` (n_max) a deposit at the particle friction under a
    10 kPa plate, ``densest`` (n_min) frictionless clumps grown and pressed at 200 kPa."""
    part = specimen_slice(config, gradation)
    specimen, contact = dict(part["specimen"]), dict(part["contact"])
    if limit == "loosest":
        specimen.update(
            method="deposit",
            deposition_friction=contact["friction"],
            preparation_stress_kpa=20.0,
            holding_stress_kpa=10.0,
        )
    elif limit == "densest":
        specimen.update(
            method="radius_expansion",
            growth_friction=0.0,
            preparation_stress_kpa=400.0,
            holding_stress_kpa=200.0,
        )
        contact["friction"] = 0.0
    else:
        raise ValueError(f"limit: unknown {limit!r}; allowed: {list(LIMITS)}")
    return {**part, "contact": contact, "specimen": specimen}


def limit_specimens(config):
    """[(labels, path)] of the porosity-limit specimens."""
    study = config["material_limits"]
    return [
        (
            {"limit": limit, "gradation": g, "replicate": seed},
            LIMIT_SPECIMEN.format(limit=limit, gradation=g, seed=seed),
        )
        for limit in LIMITS
        for g in study["gradations"]
        for seed in range(1, study["replicates"] + 1)
    ]


def critical_state_runs(config):
    """[(labels, path)] of the campaign runs whose shear zone gives n_cs."""
    sigma = config["material_limits"]["critical_state_stress_kpa"]
    return [
        ({"gradation": g, "replicate": seed}, campaign_run_path(g, sigma, seed))
        for g in config["material_limits"]["gradations"]
        for seed in replicate_seeds(config, g)
    ]


def _gradations_schema():
    return schema()["properties"]["gradations"]


def shear_slice(config):
    """What a shear run depends on besides its specimen, stress and stiffness: the test
    settings (snapshots and output interval included, not the stress list or the checkpoint
    interval), the contact law, the engine settings, the box and the solid density."""
    specimen = schema()["properties"]["specimen"]["properties"]
    test = {k: v for k, v in config["test"].items() if k not in RUNTIME_TEST_KEYS}
    return {
        "box": canonical(config["specimen"]["box"], specimen["box"]),
        "contact": _section(config, "contact"),
        "engine": _engine(config),
        "solid_density": canonical(config["specimen"]["solid_density"], specimen["solid_density"]),
        "test": canonical(test, schema()["properties"]["test"]),
    }


def config_from_specimen_slice(part):
    """A config mapping (before validation) rebuilt from a specimen slice."""
    return {
        "gradations": part["gradation"],
        "specimen": part["specimen"],
        "templates": part["templates"],
        "contact": part["contact"],
        "engine": part["engine"],
    }


def config_from_shear_slice(part, checkpoint_minutes=None):
    """A config mapping (before validation) rebuilt from a shear slice; the checkpoint
    interval is a runtime setting passed beside it."""
    test = dict(part["test"])
    if checkpoint_minutes is not None:
        test["checkpoint_minutes"] = checkpoint_minutes
    return {
        "test": test,
        "contact": part["contact"],
        "engine": part["engine"],
        "specimen": {"box": part["box"], "solid_density": part["solid_density"]},
    }


def grid_slice(config):
    """What the aggregation's strain grid depends on."""
    return {
        "interval": float(config["test"]["output_interval_strain"]),
        "max_shear_strain": float(config["test"]["max_shear_strain"]),
    }


def analysis_slice(config):
    return {
        "analysis": _section(config, "analysis"),
        "box_width": float(config["specimen"]["box"]["width"]),
    }
