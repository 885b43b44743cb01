"""Assert the job counts of a `snakemake -n --quiet rules` listing: RULE=COUNT ..."""

import sys

listing, *expected = sys.argv[1:]
counts = {}
for line in open(listing):
    parts = line.split()
    if len(parts) == 2 and parts[1].isdigit():
        counts[parts[0]] = int(parts[1])
wrong = {}
for item in expected:
    rule, count = item.split("=")
    if counts.get(rule) != int(count):
        wrong[rule] = (counts.get(rule), int(count))
print("dry-run job counts:", counts)
if wrong:
    sys.exit(f"unexpected job counts (found, expected): {wrong}")
