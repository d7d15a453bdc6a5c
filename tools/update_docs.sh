#!/usr/bin/env bash
# Rewrites the generated parts of the READMEs from the programs: host/README.md's
# configuration reference from `dexmon config --describe --markdown`. `make docs` runs it;
# tests/py/test_config_schema.py fails when a README differs from what this would write.
#   usage: tools/update_docs.sh [DEXMON]   (default build/default/bin/dexmon)
set -euo pipefail
cd "$(dirname "$0")/.."
dexmon=${1:-build/default/bin/dexmon}
begin='<!-- dexmon config --describe --markdown: begin -->'
end='<!-- dexmon config --describe --markdown: end -->'
table=$("$dexmon" config --describe --markdown)
python3 - "$begin" "$end" "$table" <<'PY'
import sys
begin, end, table = sys.argv[1:4]
p = "host/README.md"
s = open(p, encoding="utf-8").read()
a, b = s.index(begin) + len(begin), s.index(end)
new = s[:a] + "\n" + table.rstrip("\n") + "\n" + s[b:]
if new != s:
    open(p, "w", encoding="utf-8").write(new)
    print("update_docs: host/README.md rewritten")
PY
