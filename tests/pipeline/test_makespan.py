"""The makespan tool against schedules computed by hand."""

from pathlib import Path

import pytest

from rockshear.cli import main as cli_main
from rockshear.pipeline import stages
from rockshear.pipeline.config import load_config, validate
from rockshear.pipeline.makespan import (
    CALIBRATION_CHOICE,
    RATE_STUDY,
    Job,
    campaign_jobs,
    critical_path,
    job_kind,
    job_template,
    list_schedule,
    lower_bound,
    read_benchmarks,
)


def independent(*seconds):
    return [Job(f"j{i}", s) for i, s in enumerate(seconds)]


def test_lpt_on_two_cores_is_not_always_optimal():
    # LPT: core 0 runs 3, 2, 2 (ends at 7), core 1 runs 3, 2 (ends at 5); the optimum is
    # 3 + 3 | 2 + 2 + 2 = 6, which is also the bound work / cores = 12 / 2
    jobs = independent(3, 3, 2, 2, 2)
    assert list_schedule(jobs, 2).makespan == 7
    assert lower_bound(jobs, 2) == 6


def test_lpt_places_the_longest_jobs_first():
    # 5 | 4 | 3 + 2 on 3 cores: 5
    schedule = list_schedule(independent(2, 3, 4, 5), 3)
    assert schedule.makespan == 5
    assert schedule.start == {"j3": 0, "j2": 0, "j1": 0, "j0": 3}


def test_one_core_takes_the_sum():
    jobs = independent(1.5, 2, 7, 0.25)
    assert list_schedule(jobs, 1).makespan == pytest.approx(10.75)
    assert lower_bound(jobs, 1) == pytest.approx(10.75)


def test_a_chain_is_the_critical_path_whatever_the_cores():
    jobs = [Job("a", 2), Job("b", 3, ("a",)), Job("c", 4, ("b",)), Job("d", 1)]
    assert critical_path(jobs) == (9, ["a", "b", "c"])
    for cores in (1, 2, 8):
        assert list_schedule(jobs, cores).makespan == (10 if cores == 1 else 9)
    # with 1 s per job: 3 + 4 + 5 along the chain
    assert critical_path(jobs, overhead=1)[0] == 12
    assert list_schedule(jobs, 4, overhead=1).makespan == 12


def test_dependencies_hold_back_a_long_job():
    # s (1) -> r (10); x (6) and y (6) are free. On 2 cores LPT starts x and y first (the
    # long r is not ready yet): s at 6, r at 7, done at 17 (the optimum, s first, is 11)
    jobs = [Job("s", 1), Job("r", 10, ("s",)), Job("x", 6), Job("y", 6)]
    schedule = list_schedule(jobs, 2)
    assert schedule.start["r"] == 7
    assert schedule.makespan == 17
    assert lower_bound(jobs, 2) == 11.5  # work 23 / 2, above the critical path 11
    # and with 3 cores s runs at once: 1 + 10
    assert list_schedule(jobs, 3).makespan == 11


def test_a_cycle_is_refused():
    with pytest.raises(ValueError, match="cycle"):
        list_schedule([Job("a", 1, ("b",)), Job("b", 1, ("a",))], 2)


def write_benchmark(folder, rel, seconds):
    path = folder / f"{rel}.tsv"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"s\th:m:s\tmax_rss\n{seconds}\t0:00:00\t100\n")


@pytest.fixture
def campaign(tmp_path):
    bench = tmp_path / "benchmarks"
    for rel, seconds in {
        "specimen/A/seed1": 10,
        "specimen/C/seed1": 2,
        "campaign/A/50kPa/seed1": 20,
        "campaign/A/100kPa/seed1": 30,
        "calibration/k1e7/50kPa/seed1": 5,
        "calibration/k1e8/50kPa/seed1": 6,
        "aggregate/campaign": 1,
        "aggregate/calibration": 1,
    }.items():
        write_benchmark(bench, rel, seconds)
    return bench


def test_dependencies_from_the_benchmark_paths(campaign):
    jobs = {job.name: job for job in campaign_jobs(read_benchmarks(campaign))}
    assert jobs["campaign/A/50kPa/seed1"].deps == ("specimen/A/seed1",)
    assert jobs["calibration/k1e7/50kPa/seed1"].deps == ("specimen/C/seed1",)
    assert set(jobs["aggregate/campaign"].deps) == {
        "campaign/A/50kPa/seed1",
        "campaign/A/100kPa/seed1",
    }
    assert jobs["specimen/A/seed1"].deps == ()
    # specimen A, the 30 s run, the aggregation
    assert critical_path(list(jobs.values())) == (
        41,
        ["specimen/A/seed1", "campaign/A/100kPa/seed1", "aggregate/campaign"],
    )
    # work 75 s: on 1 core the sum; on 2 cores by hand: core 0 spec A (0-10), run 30
    # (10-40), agg campaign (40-41); core 1 spec C (0-2), cal 6 (2-8), cal 5 (8-13),
    # agg calibration (13-14), run 20 (14-34): 41
    assert list_schedule(list(jobs.values()), 1).makespan == 75
    assert list_schedule(list(jobs.values()), 2).makespan == 41


def test_calibration_gradation_and_calibrated_stiffness(campaign):
    write_benchmark(campaign, "specimen/A/seed1", 10)
    config = validate({"calibration": {"gradation": "A"}, "campaign": {"stiffness": "calibrated"}})
    jobs = {j.name: j for j in campaign_jobs(read_benchmarks(campaign), config)}
    assert jobs["calibration/k1e8/50kPa/seed1"].deps == ("specimen/A/seed1",)
    assert jobs["campaign/A/50kPa/seed1"].deps == ("specimen/A/seed1", "aggregate/calibration")


def test_cli_prints_the_tables(campaign, capsys):
    assert cli_main(["makespan", str(campaign), "--cores", "1", "2", "--nodes", "1", "2"]) == 0
    out = capsys.readouterr().out
    assert "8 jobs" in out and "critical path 41 s" in out
    local, cluster = out.split("\n\n")[1:3]
    rows = [line.split() for line in local.splitlines()[2:]]
    assert [(r[0], r[1]) for r in rows] == [("1", "75s"), ("2", "41s")]
    # the cluster, 30 s per job. 1 node x 2 cores, by hand (times + 30 s): core 0 spec A
    # 0-40, run 30 40-100, cal 5 100-135, agg calibration 135-166; core 1 spec C 0-32,
    # cal 6 32-68, run 20 68-118, agg campaign 118-149: 166 s (bound (75 + 240) / 2).
    # 2 nodes x 2 cores: the chain, 3 x 30 + 41 = 131 s
    rows = [line.split() for line in cluster.splitlines()[2:4]]
    assert [r[:3] + r[4:5] for r in rows] == [
        ["1", "2", "166s", "158s"],
        ["2", "4", "131s", "131s"],
    ]


def test_cli_reports_a_missing_folder(tmp_path, capsys):
    assert cli_main(["makespan", str(tmp_path / "nothing")]) == 2
    assert "not a folder" in capsys.readouterr().err


# --- the job graph from the stages' templates, against the stages' own path lists ---------
ROOT = Path(__file__).resolve().parents[2]
STUDY = load_config(ROOT / "config" / "config.yaml")


def benchmark_name(kind, output):
    """The job name the rule of ``kind`` gives the job writing ``output``."""
    return job_template(kind).format(**stages.template_wildcards(stages.JOBS[kind][0], output))


def every_job(config):
    """{job name: (kind, output)} of every simulation the stages' path lists name."""
    outputs = {
        "specimen": stages.all_specimens(config),
        "campaign": [p for _, p in stages.campaign_runs(config)],
        # the calibration's own runs (those at the campaign's stiffness are campaign runs)
        "calibration": [
            p
            for _, p in stages.calibration_runs(config)
            if stages.template_wildcards(stages.CALIBRATION_RUN, p) is not None
        ],
        "preparation_run": [p for _, p in stages.preparation_runs(config)],
        "density_run": [p for _, p in stages.density_runs(config)],
        "limit_specimen": [p for _, p in stages.limit_specimens(config)],
    }
    outputs["preparation_specimen"] = sorted(
        {
            stages.PREPARATION_SPECIMEN.format(
                **stages.template_wildcards(stages.PREPARATION_RUN, p)
            )
            for p in outputs["preparation_run"]
        }
    )
    outputs["density_specimen"] = sorted(
        {
            stages.DENSITY_SPECIMEN.format(**stages.template_wildcards(stages.DENSITY_RUN, p))
            for p in outputs["density_run"]
        }
    )
    return {benchmark_name(k, p): (k, p) for k, paths in outputs.items() for p in paths}


def test_every_simulation_of_the_stages_is_read_back_as_its_kind():
    jobs = every_job(STUDY)
    for name, (kind, _) in jobs.items():
        assert job_kind(name)[0] == kind, name
    assert {kind for kind, _ in jobs.values()} == set(stages.JOBS)


def test_a_run_needs_the_specimen_its_rule_shears():
    jobs = every_job(STUDY)
    times = {name: 1.0 for name in jobs} | {name: 1.0 for name in stages.GATHERS}
    graph = {job.name: job for job in campaign_jobs(times, STUDY)}
    for labels, path in stages.campaign_runs(STUDY):
        specimen = stages.specimen_path(labels["gradation"], labels["replicate"])
        assert graph[benchmark_name("campaign", path)].deps == (
            benchmark_name("specimen", specimen),
        )
    for labels, path in stages.calibration_runs(STUDY):
        specimen = stages.specimen_path(STUDY["calibration"]["gradation"], labels["replicate"])
        kind = "calibration" if path.startswith("results/runs/calibration/") else "campaign"
        assert graph[benchmark_name(kind, path)].deps == (benchmark_name("specimen", specimen),)
    for labels, path in stages.preparation_runs(STUDY):
        specimen = stages.PREPARATION_SPECIMEN.format(
            method=labels["method"], gradation=labels["gradation"], seed=labels["replicate"]
        )
        assert graph[benchmark_name("preparation_run", path)].deps == (
            benchmark_name("preparation_specimen", specimen),
        )
    # each gathering job waits for what its rule's input lists
    gathered = {
        "aggregate/campaign": [p for _, p in stages.campaign_runs(STUDY)],
        "aggregate/calibration": [p for _, p in stages.calibration_runs(STUDY)],
        "studies/preparation_study": [p for _, p in stages.preparation_runs(STUDY)],
        "studies/calibrate_preparation": [p for _, p in stages.density_runs(STUDY)],
        "studies/material_limits": [p for _, p in stages.limit_specimens(STUDY)]
        + [p for _, p in stages.critical_state_runs(STUDY)],
    }
    for name, outputs in gathered.items():
        needed = {n for n, (_, output) in jobs.items() if output in outputs}
        assert len(needed) == len(set(outputs)), name  # every input is a job read back
        assert needed == set(graph[name].deps), name


def test_the_rules_write_the_benchmarks_the_tool_reads():
    rules = "".join(p.read_text() for p in (ROOT / "workflow" / "rules").glob("*.smk"))
    for kind in stages.JOBS:
        assert f'stages.job_benchmark("{kind}")' in rules and f'stages.job_log("{kind}")' in rules
    for name in (*stages.GATHERS, RATE_STUDY, CALIBRATION_CHOICE):
        assert f'"benchmarks/{name}.tsv"' in rules, name
    # no two jobs share a log or benchmark file
    benchmarks = [stages.job_benchmark(kind) for kind in stages.JOBS]
    logs = [stages.job_log(kind) for kind in stages.JOBS]
    assert len(set(benchmarks)) == len(benchmarks) and len(set(logs)) == len(logs)


def test_threads_per_job_speed_up_simulations_and_take_that_many_cores():
    from rockshear.pipeline.makespan import threaded, threaded_makespan

    specimen = job_template("specimen").format(gradation="A", seed=1)
    run = job_template("campaign").format(gradation="A", sigma="50", seed=1)
    other = "analysis/envelopes"
    jobs = [Job(specimen, 100.0), Job(run, 200.0, (specimen,)), Job(other, 10.0)]
    # two threads at efficiency 0.75: simulations 1.75x faster, the rest as it was
    fast = {j.name: j.seconds for j in threaded(jobs, 2, 0.75)}
    assert fast == {specimen: pytest.approx(100 / 1.75), run: pytest.approx(200 / 1.75), other: 10}
    # 4 cores, 2 threads per job: 2 slots; the chain specimen -> run is 300 / 1.75 s
    assert threaded_makespan(jobs, 4, 2, 0.75) == pytest.approx(300 / 1.75)
    # on 1 core the threads are capped at 1: the one-thread schedule
    assert threaded_makespan(jobs, 1, 2, 0.75) == list_schedule(jobs, 1).makespan
    # perfect efficiency on 2 cores: one slot of 2 cores, every simulation twice as fast
    assert threaded_makespan(jobs, 2, 2, 1.0) == pytest.approx(150 + 10)
    with pytest.raises(ValueError, match="efficiency"):
        threaded(jobs, 2, 1.5)


def test_the_calibration_waits_for_the_campaign_runs_it_shares():
    config = validate({"campaign": {"replicates": {"A": 1, "B": 1, "C": 2}}})
    times = {
        "campaign/C/50kPa/seed1": 3.0,  # shared: C is the calibration gradation, k = 1e8
        "campaign/C/50kPa/seed2": 3.0,  # campaign seed 2 is also a calibration seed
        "campaign/A/50kPa/seed1": 3.0,  # not the calibration gradation
        "calibration/k1e7/50kPa/seed1": 1.0,
        "aggregate/calibration": 1.0,
    }
    jobs = {j.name: j for j in campaign_jobs(times, config)}
    assert set(jobs["aggregate/calibration"].deps) == {
        "campaign/C/50kPa/seed1",
        "campaign/C/50kPa/seed2",
        "calibration/k1e7/50kPa/seed1",
    }
