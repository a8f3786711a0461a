#!/usr/bin/env python3
"""The module rules of docs/architecture.md, checked: every #include "jetsim/<module>/..." in a module's
headers and sources must name the module itself or one its row of the "Modules and who may include whom"
table allows (render's rule is the sentence under the table). Run by ctest (label unit).

  scripts/check_modules.py [--root DIR]

Exit 0 when every include is allowed, 1 with one line per forbidden include, 2 when the table cannot be read.
"""
import argparse
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]jetsim/([a-z_]+)/')


def rules(architecture):
    """{module: set of modules it may include} from the table, plus render from the text under it."""
    allowed, core = {}, []
    in_table = False
    with open(architecture, encoding="utf-8") as f:
        text = f.read()
    for line in text.splitlines():
        if line.startswith("## Modules and who may include whom"):
            in_table = True
            continue
        if in_table and line.startswith("## "):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if not in_table or len(cells) != 3 or cells[0] in ("module", "---") or set(cells[0]) <= set("-"):
            continue
        core.append(cells[0])
        allowed[cells[0]] = cells[2]
    if not allowed:
        return None
    out = {}
    for module, spec in allowed.items():
        spec = spec.replace("`", "")
        m = re.match(r"all of core but (.+)", spec)
        if m:
            excluded = {w.strip() for w in m.group(1).split(",")}
            out[module] = {c for c in core if c not in excluded}
        else:
            out[module] = {w.strip() for w in spec.split(",") if w.strip() in core}
    m = re.search(r"render may\s+include ([a-z, ]+?) and ([a-z]+)", text.replace("\n", " "))
    if m:
        out["render"] = {w.strip() for w in m.group(1).split(",")} | {m.group(2)}
    return out


def sources(root, module):
    base = os.path.join(root, "core", module) if module != "render" else os.path.join(root, "render")
    for dirpath, _, files in os.walk(base):
        for name in files:
            if name.endswith((".hpp", ".cpp", ".h")):
                yield os.path.join(dirpath, name)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    a = p.parse_args()
    table = rules(os.path.join(a.root, "docs", "architecture.md"))
    if not table or "render" not in table:
        print("docs/architecture.md: cannot read the module table or render's rule", file=sys.stderr)
        return 2
    missing = [m for m in os.listdir(os.path.join(a.root, "core"))
               if os.path.isdir(os.path.join(a.root, "core", m, "src")) and m not in table]
    bad = [f"core/{m}: a module without a row in docs/architecture.md" for m in sorted(missing)]
    checked = 0
    for module, may in sorted(table.items()):
        for path in sources(a.root, module):
            with open(path, encoding="utf-8", errors="replace") as f:
                for number, line in enumerate(f, start=1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    checked += 1
                    target = m.group(1)
                    if target != module and target not in may:
                        bad.append(f"{os.path.relpath(path, a.root)}:{number}: {module} may not include {target} "
                                   f"(allowed: {', '.join(sorted(may)) or 'none'})")
    for b in bad:
        print(b)
    print(f"{checked} includes of {len(table)} modules checked, {len(bad)} forbidden")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
