#!/usr/bin/env bash
# The small campaign (config/small.yaml) on a real single-node SLURM cluster, through
# snakemake-executor-plugin-slurm and the workflow profile workflow/profiles/slurm:
#
#   1. installs Slurm and munge (Debian packages; needs root) and the executor plugin (pip,
#      into the active Python environment), and starts munged, slurmctld and slurmd with
#      their own key, socket, ports and state under a temporary folder (slurm.conf is also
#      copied to /etc/slurm/slurm.conf for the job steps, and removed at the end; an
#      existing one that this script did not write is never overwritten);
#   2. runs the campaign on the cluster, and the same campaign locally (--cores 2), each in
#      its own temporary working directory, and checks that the datasets are identical
#      (targets `campaign calibrate`: the simulations and results/datasets/*.nc; TARGETS
#      overrides them);
#   3. makes one run fail on the cluster (ROCKSHEAR_INJECT_FAILURE, --keep-going) and checks
#      that the failure is reported with its log file, that every other job finishes and
#      keeps its output, and that a resubmission reruns only the failed run and the
#      aggregation downstream of it (dry run, then the real run, whose datasets must again
#      equal the local ones).
#
# Everything it started is stopped by pid on exit, failure included; it can be re-run on
# the same machine (daemons a killed earlier run left behind are stopped first, by the pid
# files it keeps in $PIDS_DIR). Uses `python` and `snakemake` of the active environment:
#   . .ci-venv/bin/activate && bash tests/cluster/run_slurm.sh
# Environment: SLURM_PLUGIN_VERSION (default 2.8.0), KEEP=1 keeps the temporary folder.
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
plugin_version=${SLURM_PLUGIN_VERSION:-2.8.0}
marker="campaign/B/50kPa" # the run made to fail: results/runs/campaign/B/50kPa/seed1.nc
# (not an A run: the calibration, on A, shares those)
failed_log="logs/$marker/seed1.log"
# the simulations and their aggregation into results/datasets/*.nc (what scales out);
# TARGETS=all runs the analysis and figure rules too (about 3 x longer)
targets=${TARGETS:-campaign calibrate}
PIDS_DIR=/run/rockshear-slurm-test # pid files of the daemons, for a re-run's clean-up
# the clients inside a job read the default path: the plugin's job step drops SLURM_CONF
# from the environment of the srun it starts (snakemake-executor-plugin-slurm-jobstep)
etc_conf=/etc/slurm/slurm.conf
conf_marker="# written by tests/cluster/run_slurm.sh"

t0=$(date +%s)
stage_start=$t0
stage() {
    local now
    now=$(date +%s)
    echo
    echo "==== [$((now - t0)) s, previous stage $((now - stage_start)) s] $*"
    stage_start=$now
}
fail() {
    echo "FAILED: $*" >&2
    exit 1
}

# ---------------------------------------------------------------- teardown (by pid)
tmp=""
stop_pid() { # stop one process by pid: TERM, then KILL after 10 s
    local pid=$1
    kill -0 "$pid" 2>/dev/null || return 0
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 50); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.2
    done
    kill -KILL "$pid" 2>/dev/null || true
}
stop_daemons() { # the daemons named in $PIDS_DIR (this run's or a killed earlier run's)
    local name pid
    for name in slurmd slurmctld munged; do
        [ -f "$PIDS_DIR/$name.pid" ] || continue
        pid=$(cat "$PIDS_DIR/$name.pid")
        # only a process of ours: its command line names a rockshear-slurm folder
        if [ -r "/proc/$pid/cmdline" ] && tr '\0' ' ' <"/proc/$pid/cmdline" | grep -q rockshear-slurm; then
            stop_pid "$pid"
        fi
        rm -f "$PIDS_DIR/$name.pid"
    done
}
cancel_jobs() { # the jobs on our cluster (if its slurm.conf is ours and it answers)
    head -1 "$etc_conf" 2>/dev/null | grep -qF "$conf_marker" || return 0
    timeout 10 scancel --user root >/dev/null 2>&1 || return 0
    for _ in $(seq 20); do # slurmd stops the job steps: wait until the queue is empty
        [ -z "$(timeout 5 squeue -h -t running,completing,pending -o %i 2>/dev/null)" ] && break
        sleep 0.5
    done
}
cleanup() {
    local rc=$?
    set +e
    stage "teardown"
    cancel_jobs # jobs still queued or running when a stage failed
    stop_daemons
    if head -1 "$etc_conf" 2>/dev/null | grep -qF "$conf_marker"; then rm -f "$etc_conf"; fi
    if [ -n "$tmp" ] && [ "${KEEP:-0}" != 1 ]; then
        rm -rf "$tmp"
    elif [ -n "$tmp" ]; then
        echo "kept $tmp"
    fi
    echo "total: $(($(date +%s) - t0)) s, exit status $rc"
    if [ "$rc" = 0 ]; then echo "cluster test PASSED"; else echo "cluster test FAILED"; fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---------------------------------------------------------------- packages
stage "install: Slurm and munge (apt), snakemake-executor-plugin-slurm $plugin_version (pip)"
[ "$(id -u)" = 0 ] || fail "needs root (apt-get, daemons)"
command -v python >/dev/null && command -v snakemake >/dev/null ||
    fail "activate the project's environment first (python and snakemake on PATH)"
packages="slurmctld slurmd slurm-client munge"
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    # the packages' scripts try to start services; without an init system they cannot
    # (harmless): the daemons are started below
    apt-get install -y -qq --no-install-recommends $packages >/dev/null 2>&1 || {
        apt-get update -qq && apt-get install -y -qq --no-install-recommends $packages >/dev/null
    }
fi
slurmctld -V
python -m pip install --quiet --disable-pip-version-check \
    "snakemake-executor-plugin-slurm==$plugin_version"
python -m pip show snakemake-executor-plugin-slurm | grep -E '^(Name|Version)'
snakemake --version | sed 's/^/snakemake /'

# ---------------------------------------------------------------- cluster up
stage "start: munged, slurmctld, slurmd (single node)"
mkdir -p "$PIDS_DIR"
cancel_jobs # left behind by an earlier run that was killed (its trap never ran)
stop_daemons
tmp=$(mktemp -d /tmp/rockshear-slurm.XXXXXX)
chmod 711 "$tmp" # munged runs as the munge user and must reach its folder
state="$tmp/state"
mkdir -p "$state/ctld" "$state/spool" "$tmp/munge"
host=$(hostname -s)
ncpu=$(nproc)
mem_mib=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
ports=$(python - <<'EOF'
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in socks))
EOF
)
read -r ctld_port slurmd_port <<<"$ports"

# munge: an own key, socket and pid file, run as the munge user (a munged of the machine,
# if any, is left alone)
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$tmp/munge"
chmod 700 "$tmp/munge"
chmod 400 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket"
runuser -u munge -- /usr/sbin/munged --force --socket="$socket" \
    --key-file="$tmp/munge/munge.key" --pid-file="$tmp/munge/munged.pid" \
    --log-file="$tmp/munge/munged.log" --seed-file="$tmp/munge/munged.seed"
for _ in $(seq 50); do [ -s "$tmp/munge/munged.pid" ] && break; sleep 0.1; done
cp "$tmp/munge/munged.pid" "$PIDS_DIR/munged.pid"
munge --socket="$socket" -n | unmunge --socket="$socket" >/dev/null || fail "munge does not work"

if [ -e "$etc_conf" ] && ! head -1 "$etc_conf" | grep -qF "$conf_marker"; then
    fail "$etc_conf exists and was not written by this test: not overwriting a real cluster's"
fi
mkdir -p "$(dirname "$etc_conf")"
SLURM_CONF="$tmp/slurm.conf"
cat >"$SLURM_CONF" <<EOF
$conf_marker: one node, no accounting
ClusterName=rockshear-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=500
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# squeue must still list a finished job when the plugin polls (>= 3 x its init seconds)
MinJobAge=300
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$ncpu RealMemory=$mem_mib State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
cp "$SLURM_CONF" "$etc_conf"
slurmctld -c -f "$SLURM_CONF"
for _ in $(seq 50); do [ -s "$state/slurmctld.pid" ] && break; sleep 0.1; done
cp "$state/slurmctld.pid" "$PIDS_DIR/slurmctld.pid"
slurmd -f "$SLURM_CONF"
for _ in $(seq 50); do [ -s "$state/slurmd.pid" ] && break; sleep 0.1; done
cp "$state/slurmd.pid" "$PIDS_DIR/slurmd.pid"
node_state=""
for _ in $(seq 60); do
    node_state=$(sinfo -h -N -o %t 2>/dev/null || true)
    [ "$node_state" = idle ] && break
    sleep 0.5
done
[ "$node_state" = idle ] || {
    tail -20 "$state/slurmctld.log" "$state/slurmd.log" >&2
    fail "the node is not idle (state: '$node_state')"
}
sinfo -N -o "%N %t %c CPUs %m MB"

# ---------------------------------------------------------------- helpers
new_workdir() { # a working directory with config/small.yaml as its config
    local dir="$tmp/$1"
    mkdir -p "$dir/config"
    cp "$repo/config/small.yaml" "$dir/config/config.yaml"
    echo "$dir"
}
on_cluster() { # on_cluster WORKDIR SNAKEMAKE-ARGS...: through sbatch, squeue polled
    local dir=$1
    shift
    snakemake --snakefile "$repo/Snakefile" --directory "$dir" \
        --workflow-profile "$repo/workflow/profiles/slurm" \
        --slurm-status-command squeue --slurm-no-account \
        --slurm-init-seconds-before-status-checks 3 --seconds-between-status-checks 3 \
        --latency-wait 10 --jobs 4 "$@"
}
compare() { # compare DIR_A DIR_B: the datasets (and the runs and specimens) are identical
    python - "$1" "$2" <<'EOF'
"""Identical values, coordinates, dims and attributes, except the provenance attributes that
legitimately differ between two checkouts or working directories."""
import sys
from pathlib import Path

import xarray as xr

# where and from which checkout a file was made: not a property of the result
IGNORED_ATTRS = {"git_commit", "specimen_file", "history", "date_created", "hostname"}


def stripped(ds):
    ds = ds.copy()
    ds.attrs = {k: v for k, v in ds.attrs.items() if k not in IGNORED_ATTRS}
    for name in ds.variables:
        ds[name].attrs = {k: v for k, v in ds[name].attrs.items() if k not in IGNORED_ATTRS}
    return ds


a, b = (Path(p) for p in sys.argv[1:3])
datasets = sorted(p.relative_to(a) for p in (a / "results" / "datasets").glob("*.nc"))
others = sorted(
    p.relative_to(a)
    for sub in ("runs", "specimens")
    for p in (a / "results" / sub).rglob("*.nc")
)
if len(datasets) != 2:
    sys.exit(f"expected 2 datasets in {a}/results/datasets, found {datasets}")
for rel in datasets + others:
    if not (b / rel).exists():
        sys.exit(f"{rel}: missing in {b}")
    with xr.open_dataset(a / rel) as x, xr.open_dataset(b / rel) as y:
        x, y = stripped(x.load()), stripped(y.load())
        if not x.identical(y):
            for name in sorted(set(x.variables) | set(y.variables)):
                if name not in x or name not in y or not x[name].identical(y[name]):
                    print(f"  first difference: variable {name}", file=sys.stderr)
                    break
            else:
                diff = {k for k in set(x.attrs) | set(y.attrs) if x.attrs.get(k) != y.attrs.get(k)}
                print(f"  differing attributes: {sorted(diff)}", file=sys.stderr)
            sys.exit(f"{rel}: differs between {a} and {b}")
print(f"identical: {len(datasets)} datasets ({', '.join(p.name for p in datasets)}), "
      f"{len(others)} run and specimen files; ignored attributes: {sorted(IGNORED_ATTRS)}")
EOF
}
steps_done() { # "DONE TOTAL" from snakemake's last "N of M steps" line (0 0 if none)
    grep -oE "^[0-9]+ of [0-9]+ steps" "$1" | tail -1 | awk '{print $1, $3} END {if (!NR) print 0, 0}'
}
job_table() { # the "Job stats" table of a snakemake output
    awk '/^Job stats:/ {on = 1; next} on && /^$/ {if (seen) exit; next}
        on {seen = 1; print "  " $0}' "$1"
}
expect_in() { # expect_in FILE PATTERN WHAT
    grep -qE -- "$2" "$1" || fail "$3: no '$2' in $1"
    echo "ok: $3"
}

# ---------------------------------------------------------------- runs
stage "cluster run: config/small.yaml through --executor slurm (targets: $targets)"
cluster=$(new_workdir cluster)
# shellcheck disable=SC2086
on_cluster "$cluster" $targets >"$tmp/cluster.out" 2>&1 || {
    tail -40 "$tmp/cluster.out"
    fail "the cluster run failed (output above)"
}
job_table "$tmp/cluster.out"
submitted=$(grep -c "has been submitted with SLURM jobid" "$tmp/cluster.out" || true)
read -r done_jobs total_jobs <<<"$(steps_done "$tmp/cluster.out")"
echo "SLURM jobs submitted: $submitted; $done_jobs of $total_jobs jobs done"
[ "$done_jobs" = "$total_jobs" ] || fail "not all jobs of the cluster run are done"
[ "$submitted" -ge $((total_jobs - 2)) ] || fail "expected one SLURM job per rule job"

stage "local run: the same config and targets on --cores 2"
local_dir=$(new_workdir local)
# shellcheck disable=SC2086
snakemake --snakefile "$repo/Snakefile" --directory "$local_dir" --cores 2 $targets \
    >"$tmp/local.out" 2>&1 || {
    tail -40 "$tmp/local.out"
    fail "the local run failed (output above)"
}
read -r done_local total_local <<<"$(steps_done "$tmp/local.out")"
echo "$done_local of $total_local jobs done"

stage "compare: cluster and local results"
compare "$local_dir" "$cluster"

stage "injected failure on the cluster: ROCKSHEAR_INJECT_FAILURE=$marker, --keep-going"
faulty=$(new_workdir faulty)
rc=0
# --retries 1 (the profile has 2): one retry shows the attempt-scaled resources
# shellcheck disable=SC2086
# the fault injection is test-only: tests/workflow/fault_injection/sitecustomize.py
ROCKSHEAR_INJECT_FAILURE="$marker" PYTHONPATH="$repo/tests/workflow/fault_injection${PYTHONPATH:+:$PYTHONPATH}" on_cluster "$faulty" --keep-going --retries 1 $targets \
    >"$tmp/faulty.out" 2>&1 || rc=$?
[ "$rc" != 0 ] || fail "the run with an injected failure exited 0"
echo "snakemake exit status $rc (expected non-zero)"
read -r done_faulty total_faulty <<<"$(steps_done "$tmp/faulty.out")"
echo "$done_faulty of $total_faulty jobs done"
grep -E "^Error in rule|^ +(message|log): .*(FAILED|check log)" "$tmp/faulty.out" |
    sed -e 's/^ */  /' -e "s|$faulty/||"
expect_in "$tmp/faulty.out" "^Error in rule campaign_run" "the failed rule is reported"
expect_in "$tmp/faulty.out" "^ +log: $failed_log, .*slurm_logs/.*\.log \(check log" \
    "the failure names the run's log file ($failed_log) and its SLURM log"
expect_in "$faulty/$failed_log" "injected failure" "the run's log file holds the error"
slurm_log=$(grep -oE "log: $failed_log, [^ ]+\.log" "$tmp/faulty.out" | head -1 | sed 's/.*, //')
[ -f "$slurm_log" ] || fail "the SLURM log of the failed job is not kept ($slurm_log)"
echo "ok: the SLURM log of the failed job is kept: ${slurm_log#"$faulty"/}"
# the retry asked for more: runtime and mem_mb grow with the attempt (rules' resources)
python - "$tmp/faulty.out" "results/runs/$marker/seed1.nc" <<'EOF'
import re
import sys

output = sys.argv[2]
blocks, block = [], None  # the "rule NAME:" blocks of the output: the indented lines
for line in open(sys.argv[1]):
    if re.match(r"(local)?rule \w+:", line):
        block = []
        blocks.append(block)
    elif block is not None and line.startswith(" "):
        block.append(line.strip())
    else:
        block = None
asked = [
    (int(m["runtime"]), int(m["mem"]))
    for block in blocks
    if f"output: {output}" in block
    for m in re.finditer(r"mem_mb=(?P<mem>\d+),.*runtime=(?P<runtime>\d+)", "\n".join(block))
]
print(f"attempts of {output}: (runtime min, mem_mb) = {asked}")
if len(asked) != 2 or not (asked[1][0] > asked[0][0] and asked[1][1] > asked[0][1]):
    sys.exit("expected 2 attempts, the retry asking for more time and memory")
print("ok: the retry asked for more time and memory")
EOF
[ ! -e "$faulty/results/runs/$marker/seed1.nc" ] || fail "the failed run left an output"
[ ! -e "$faulty/results/datasets/campaign.nc" ] || fail "campaign.nc made without all runs"
kept=0
for path in \
    results/specimens/A/seed1.nc results/specimens/B/seed1.nc \
    results/runs/campaign/A/25kPa/seed1.nc results/runs/campaign/B/25kPa/seed1.nc \
    results/runs/campaign/A/50kPa/seed1.nc results/datasets/calibration.nc \
    results/runs/calibration/k3e6/25kPa/seed1.nc results/runs/calibration/k3e6/50kPa/seed1.nc; do
    [ -s "$faulty/$path" ] || fail "the independent job's output $path is missing"
    kept=$((kept + 1))
done
echo "ok: the $kept outputs of the other simulation and aggregation jobs are there"

stage "resubmission without the injection: only the failed run and what needs it"
# shellcheck disable=SC2086
snakemake --snakefile "$repo/Snakefile" --directory "$faulty" $targets -n --quiet rules \
    >"$tmp/dry.out" 2>&1 || {
    cat "$tmp/dry.out"
    fail "dry run failed"
}
python - "$tmp/dry.out" "$((total_faulty - done_faulty))" <<'EOF'
import sys

counts = {}
for line in open(sys.argv[1]):
    parts = line.split()
    if len(parts) == 2 and parts[1].isdigit():
        counts[parts[0]] = int(parts[1])
print("dry run of the resubmission:", counts)
left = int(sys.argv[2])  # the jobs the faulty run did not finish
if counts.get("total") != left:
    sys.exit(f"expected the {left} jobs the faulty run did not finish, not {counts.get('total')}")
for rule, count in {"campaign_run": 1, "aggregate_campaign": 1}.items():
    if counts.get(rule) != count:
        sys.exit(f"expected {count} {rule} job(s), found {counts.get(rule)}")
for rule in ("specimen", "calibration_run", "aggregate_calibration"):
    if rule in counts:
        sys.exit(f"{rule} would rerun: its outputs were complete")
print(f"ok: only the failed run and the {left - 1} jobs downstream of it")
EOF
# shellcheck disable=SC2086
on_cluster "$faulty" $targets >"$tmp/resubmit.out" 2>&1 || {
    tail -40 "$tmp/resubmit.out"
    fail "the resubmission failed"
}
job_table "$tmp/resubmit.out"
resubmitted=$(grep -c "has been submitted with SLURM jobid" "$tmp/resubmit.out" || true)
read -r done_re total_re <<<"$(steps_done "$tmp/resubmit.out")"
echo "SLURM jobs submitted by the resubmission: $resubmitted; $done_re of $total_re jobs done"
[ "$total_re" = "$((total_faulty - done_faulty))" ] && [ "$done_re" = "$total_re" ] ||
    fail "the resubmission ran other jobs than the dry run listed"
expect_in "$tmp/resubmit.out" "output: results/runs/$marker/seed1.nc" "the failed run was rerun"
compare "$local_dir" "$faulty"
