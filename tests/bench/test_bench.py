"""The benchmark command runs end to end and prints the figures it promises."""

import json
import os
import subprocess
import sys

import pytest

REQUIRED = {
    "sphere_steps_per_s",
    "body_steps_per_s",
    "bodies",
    "spheres",
    "contacts_per_sphere",
    "dt",
    "steps",
    "wall_s",
    "rebuilds",
}


@pytest.fixture(scope="module")
def cache_env(tmp_path_factory):
    # keep the packing cache out of the user's home
    return {**os.environ, "XDG_CACHE_HOME": str(tmp_path_factory.mktemp("cache"))}


def _bench(env, *args):
    command = [sys.executable, "-m", "rockshear.cli", "bench", "--parents", "40", "--steps", "200"]
    result = subprocess.run([*command, *args], capture_output=True, text=True, check=True, env=env)
    return result.stdout


def test_bench_json_reports_throughput_of_a_clump_packing(cache_env):
    report = json.loads(_bench(cache_env, "--json"))
    assert REQUIRED <= set(report)
    assert report["bodies"] == 40
    assert report["spheres"] > report["bodies"]  # clumps have several members
    assert report["steps"] == 200 and report["sphere_steps_per_s"] > 0
    assert report["contacts_per_sphere"] > 0  # the packing is in contact, not floating


def test_bench_spheres_has_one_member_per_body(cache_env):
    report = json.loads(_bench(cache_env, "--json", "--particles", "spheres"))
    assert report["spheres"] == report["bodies"] == 40


def test_bench_repeats_the_same_work_and_reports_the_median(cache_env):
    report = json.loads(_bench(cache_env, "--json", "--repeat", "3"))
    assert report["repeats"] == 3 and len(report["wall_s_all"]) == 3
    assert report["wall_s"] == sorted(report["wall_s_all"])[1]
    assert report["sphere_steps_per_s"] == pytest.approx(
        report["steps"] * report["spheres"] / report["wall_s"]
    )


def test_a_new_packing_removes_those_of_older_engine_versions(tmp_path):
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    folder = tmp_path / "rockshear" / "bench"
    folder.mkdir(parents=True)
    stale = folder / "packing-spheres-40-0123456789ab.npz"  # same kind and size, old engine
    legacy = folder / "packing-spheres-ba9876543210.npz"  # named before the size was in it
    other_size = folder / "packing-spheres-700-0123456789ab.npz"
    other_kind = folder / "packing-clumps-40-0123456789ab.npz"
    for path in (stale, legacy, other_size, other_kind):
        path.write_bytes(b"")
    _bench(env, "--particles", "spheres")
    assert not stale.exists() and not legacy.exists()
    assert other_size.exists() and other_kind.exists()
    assert len(list(folder.glob("packing-spheres-40-*.npz"))) == 1  # the new one


def test_bench_rejects_unknown_particle_kind():
    command = [sys.executable, "-m", "rockshear.cli", "bench", "--particles", "cubes"]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode != 0 and "--particles" in result.stderr


def test_the_bench_box_grows_with_the_particle_count_so_the_column_fits():
    """At 7000 particles the 0.30 x 0.30 m box of 700 held a loose column above its 0.7 m
    walls; the footprint grows as sqrt(N / 700), so the column keeps its height."""
    from rockshear.bench.benchmark import N_PARENTS, bench_box, build_scene

    base = bench_box(N_PARENTS)
    assert (base.length, base.width) == (0.30, 0.30)
    assert bench_box(40).length == base.length  # never smaller than the 700 box
    for n in (7000, 30000):
        box = bench_box(n)
        assert box.length * box.width == pytest.approx(base.length * base.width * n / N_PARENTS)
        assert box.height == base.height
    assert bench_box(7000).wall_height == base.wall_height == 0.7
    assert bench_box(30000).wall_height == 0.8
    # the placement used to fail: "the column reaches z = 0.705 m, above the box walls" (and
    # 0.703 m at 30 000 clumps under 0.7 m walls)
    scene, box, walls = build_scene("spheres", 7000)
    assert len(scene._bodies) == 7000
    assert box.length == bench_box(7000).length


def test_bench_reports_threads_parents_and_peak_memory(cache_env):
    report = json.loads(_bench(cache_env, "--json", "--particles", "spheres", "--threads", "2"))
    assert report["parents"] == 40
    assert report["threads"] == min(2, report["threads"]) >= 1
    assert 50 < report["max_rss_mb"] < 2000  # the interpreter, numba and the packing
    assert report["host_steal"] is None or 0.0 <= report["host_steal"] <= 1.0


def test_the_text_report_says_what_the_host_stole(cache_env):
    assert "host steal" in _bench(cache_env, "--particles", "spheres")


def test_both_body_orders_time_the_same_packing(cache_env):
    """Renumbering by cell is a permutation: the same bodies and spheres, and after the
    timed steps (the same motion up to rounding) the same contacts within 2 %."""
    cell = json.loads(_bench(cache_env, "--json", "--order", "cell"))
    placement = json.loads(_bench(cache_env, "--json", "--order", "placement"))
    assert (cell["order"], placement["order"]) == ("cell", "placement")
    assert (cell["bodies"], cell["spheres"]) == (placement["bodies"], placement["spheres"])
    assert cell["contacts"] == pytest.approx(placement["contacts"], rel=0.02)
