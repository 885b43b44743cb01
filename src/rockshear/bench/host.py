"""What the host took from a timing: the CPU time a hypervisor gave to other guests.

On a virtual machine the kernel counts "steal" time, when a vCPU was ready to run but the
hypervisor ran something else. A timing taken while the host steals a few percent or more
is slower by about that much, and noisier: its figure says more about the neighbours than
about the code. Linux reports it on the first line of /proc/stat (user nice system idle
iowait irq softirq steal ..., in clock ticks summed over the CPUs).
"""

from pathlib import Path

PROC_STAT = Path("/proc/stat")
STEAL = 7  # the field after "cpu"
COUNTED = 8  # user .. steal; guest time is already inside user
NOISY_STEAL = 0.02  # a stolen share above which a timing is mostly the neighbours'


def parse_cpu_line(line):
    """(steal, total) clock ticks from the ``cpu`` line of /proc/stat."""
    fields = line.split()
    if not fields or fields[0] != "cpu" or len(fields) < 1 + COUNTED:
        raise ValueError(f"not the cpu line of /proc/stat: {line!r}")
    ticks = [int(v) for v in fields[1 : 1 + COUNTED]]
    return ticks[STEAL], sum(ticks)


def cpu_ticks(path=PROC_STAT):
    """(steal, total) ticks since boot, or None where the system does not report them."""
    try:
        with open(path) as f:
            return parse_cpu_line(f.readline())
    except (OSError, ValueError):
        return None


def steal_share(before, after):
    """The fraction of the CPU time between two cpu_ticks() readings that was stolen, or
    None when either reading is missing or no tick passed."""
    if before is None or after is None or after[1] <= before[1]:
        return None
    return (after[0] - before[0]) / (after[1] - before[1])


def steal_percent(share):
    """The stolen share as a CSV cell: a percentage to 0.1, blank where it was not
    reported."""
    return "" if share is None else round(100 * share, 1)


def steal_text(share):
    """The stolen share for a report, with a warning where it makes the timing noisy."""
    if share is None:
        return "not reported by this system"
    text = f"{100 * share:.1f} % of the CPU time (the hypervisor ran other guests)"
    if share >= NOISY_STEAL:
        text += ": the figures above are slowed by about as much, and noisy"
    return text
