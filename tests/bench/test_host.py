"""The host's stolen CPU time: read from /proc/stat's cpu line, as a share of the ticks
between two readings."""

import os
import time

import pytest

from rockshear.bench.host import (
    NOISY_STEAL,
    cpu_ticks,
    parse_cpu_line,
    steal_percent,
    steal_share,
    steal_text,
)

# user nice system idle iowait irq softirq steal guest guest_nice
LINE = "cpu  10019430 0 442347 4890583 11381 0 3972 150434 0 0\n"


def test_the_cpu_line_gives_steal_and_the_sum_of_the_eight_counted_fields():
    steal, total = parse_cpu_line(LINE)
    assert steal == 150434
    assert total == 10019430 + 442347 + 4890583 + 11381 + 3972 + 150434  # guest not again


def test_the_share_is_the_stolen_ticks_over_all_ticks_between_the_readings():
    """10 s on 2 vCPUs at 100 Hz: 2000 ticks, 715 of them stolen (a reading of this host)."""
    assert steal_share((150434, 15518147), (151149, 15520147)) == pytest.approx(0.3575)
    assert steal_share((5, 100), (5, 300)) == 0.0


def test_a_missing_or_empty_reading_gives_no_share():
    assert steal_share(None, (1, 10)) is None
    assert steal_share((1, 10), None) is None
    assert steal_share((1, 10), (1, 10)) is None  # no tick passed


def test_a_file_without_the_cpu_line_reads_as_unreported(tmp_path):
    bad = tmp_path / "stat"
    bad.write_text("intr 1 2 3\n")
    assert cpu_ticks(bad) is None
    assert cpu_ticks(tmp_path / "absent") is None
    with pytest.raises(ValueError, match="cpu line"):
        parse_cpu_line("cpu0 1 2 3 4 5 6 7 8\n")


def test_the_report_warns_only_where_the_steal_makes_the_timing_noisy():
    assert steal_text(None) == "not reported by this system"
    assert steal_text(0.004).startswith("0.4 %") and "noisy" not in steal_text(0.004)
    assert "noisy" in steal_text(NOISY_STEAL) and steal_text(0.36).startswith("36.0 %")


def test_the_csv_cell_is_a_percentage_or_blank():
    assert steal_percent(0.3575) == 35.8 and steal_percent(0.0) == 0.0
    assert steal_percent(None) == ""


@pytest.mark.skipif(not os.path.exists("/proc/stat"), reason="no /proc/stat here")
def test_this_system_reports_ticks_that_grow():
    first = cpu_ticks()
    time.sleep(0.2)  # idle ticks count too: 20 per CPU at 100 Hz
    second = cpu_ticks()
    assert first is not None and second[1] > first[1] and second[0] >= first[0]
    assert 0.0 <= steal_share(first, second) <= 1.0
