"""The benchmark CSVs keep their rows when a script gains a column."""

import csv

from rockshear.bench.records import append_rows


def read(path):
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_rows_append_under_the_same_header(tmp_path):
    path = tmp_path / "bench.csv"
    append_rows(path, ["a", "b"], [{"a": 1, "b": 2}])
    append_rows(path, ["a", "b"], [{"a": 3, "b": 4}])
    assert read(path) == [{"a": "1", "b": "2"}, {"a": "3", "b": "4"}]
    assert path.read_text().count("a,b") == 1


def test_a_new_column_keeps_the_old_rows_blank_in_it(tmp_path):
    path = tmp_path / "bench.csv"
    append_rows(path, ["a", "b"], [{"a": 1, "b": 2}])
    append_rows(path, ["a", "b", "steal"], [{"a": 3, "b": 4, "steal": 0.5}])
    assert read(path) == [
        {"a": "1", "b": "2", "steal": ""},
        {"a": "3", "b": "4", "steal": "0.5"},
    ]


def test_a_dropped_column_is_kept_at_the_end(tmp_path):
    path = tmp_path / "bench.csv"
    append_rows(path, ["a", "old"], [{"a": 1, "old": 9}])
    append_rows(path, ["a"], [{"a": 2}])
    assert read(path) == [{"a": "1", "old": "9"}, {"a": "2", "old": ""}]
