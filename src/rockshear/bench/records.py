"""The benchmark scripts' CSV files: rows appended under one header that may grow.

A script that gains a column (the host's stolen share, say) keeps its older rows: the file is
rewritten under the new header, the old rows blank in the new columns, before new rows are
appended."""

import csv
from pathlib import Path


def append_rows(path, fields, rows):
    """Append ``rows`` (dicts) to the CSV at ``path`` under the columns ``fields``; a file
    with other columns is first rewritten under ``fields`` (unknown columns kept at the end)."""
    path = Path(path)
    old, old_header, header = [], None, list(fields)
    if path.exists():
        with path.open(newline="") as f:
            reader = csv.DictReader(f)
            old, old_header = list(reader), reader.fieldnames or []
            header += [k for k in old_header if k not in header]
    rewrite = old_header != header
    with path.open("w" if rewrite else "a", newline="") as f:
        writer = csv.DictWriter(f, header, restval="")
        if rewrite:
            writer.writeheader()
            writer.writerows(old)
        writer.writerows(rows)
