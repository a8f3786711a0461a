#!/usr/bin/env python3
"""docs/scenario-keys.md is `jetsim keys --markdown` (run by ctest: the doc must be regenerated with the schema)."""
import subprocess
import sys

jetsim, doc = sys.argv[1], sys.argv[2]
out = subprocess.run([jetsim, "keys", "--markdown"], capture_output=True, text=True, check=True).stdout
with open(doc, encoding="utf-8") as f:
    if f.read() != out:
        print(f"{doc} is not current: regenerate it with `{jetsim} keys --markdown > {doc}`")
        sys.exit(1)
print(f"{doc} is current ({out.count(chr(10))} lines)")
