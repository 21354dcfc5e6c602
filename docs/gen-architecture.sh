#!/usr/bin/env bash
# Draws the layers of the project from the build: `cmake --graphviz` on a configured build
# folder gives every target and link; this script keeps the project's own libraries and the
# executables of nodes/, puts each library into its layer (the folder common/<layer>/<lib>/ that
# defines it; libraries defined in nodes/ are the apps layer), removes the links that follow
# from others (transitive reduction) and renders the picture with dot.
#
#   docs/gen-architecture.sh [BUILD_DIR [OUT.svg]]      (defaults: build docs/architecture-layers.svg)
#
# Needs cmake, python3 and Debian's graphviz (apt-get install graphviz). Re-running cmake on the
# build folder only regenerates its build files; nothing is compiled.
set -euo pipefail

build="${1:-build}"
out="${2:-docs/architecture-layers.svg}"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  echo "gen-architecture: '$build' is not a configured build folder (no CMakeCache.txt);" \
    "run launch-scripts/build first or pass BUILD_DIR" >&2
  exit 2
fi
for tool in cmake python3 dot; do
  if ! command -v "$tool" > /dev/null; then
    echo "gen-architecture: '$tool' not found; apt-get install cmake python3 graphviz" >&2
    exit 2
  fi
done
src="$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt")"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

cmake --graphviz="$tmp/targets.dot" "$build" > "$tmp/cmake.log"

python3 - "$tmp/targets.dot" "$src" > "$tmp/layers.dot" << 'EOF'
import os, re, sys

dot_file, src = sys.argv[1], sys.argv[2]
LAYERS = ["base", "io", "domain", "protocols", "loop", "apps", "nodes"]
# Before the move into layer folders (common/<lib>/), the layer of each library by name.
FLAT = {"core": "base", "rt": "base", "proc": "base", "plot": "base", "transport": "io",
        "web": "io", "cli": "io", "device": "domain", "scenes": "domain",
        "collision": "domain", "coupling": "domain", "identification": "domain",
        "evaluation": "domain", "training": "protocols", "session": "protocols",
        "haptics": "loop"}

# Where each target is defined: (kind, layer).
defined = {}
pattern = re.compile(r"^\s*(hvt_add_library|add_library|hvt_add_executable|add_executable)"
                     r"\(\s*([A-Za-z0-9_]+)", re.M)
for root, dirs, files in os.walk(src):
    dirs[:] = [d for d in dirs if not d.startswith(".") and d != "build"]
    if "CMakeLists.txt" not in files:
        continue
    rel = os.path.relpath(root, src).split(os.sep)
    text = open(os.path.join(root, "CMakeLists.txt"), encoding="utf-8").read()
    for macro, name in pattern.findall(text):
        kind = "exe" if "executable" in macro else "lib"
        if macro == "hvt_add_library":
            name = "hvt_" + name
        if rel[0] == "common" and len(rel) >= 3 and rel[1] in LAYERS:
            layer = rel[1]
        elif rel[0] == "common" and len(rel) >= 2:
            layer = FLAT.get(rel[1])
        elif rel[0] == "nodes":
            layer = "nodes" if kind == "exe" else "apps"
        elif rel[0] == "idl":
            layer = "io"
        else:
            layer = None  # tests, benchmarks, fuzzers: not part of the picture
        if layer and name != "hvt":
            defined[name] = layer

node_re = re.compile(r'^\s*"(node\d+)"\s*\[\s*label\s*=\s*"([^"\\]*)')
edge_re = re.compile(r'^\s*"(node\d+)"\s*->\s*"(node\d+)"')
label, edges = {}, set()
for line in open(dot_file, encoding="utf-8"):
    m = node_re.match(line)
    if m:
        label[m.group(1)] = m.group(2)
        continue
    m = edge_re.match(line)
    if m:
        edges.add((m.group(1), m.group(2)))

keep = {n: l for n, l in label.items() if l in defined}
links = {(keep[a], keep[b]) for a, b in edges if a in keep and b in keep and a != b}

# Transitive reduction: drop a -> b when b is reached from a through another target.
def reaches(a, b, skip):
    todo, seen = [x for (y, x) in links if y == a and (y, x) != skip], set()
    while todo:
        x = todo.pop()
        if x == b:
            return True
        if x not in seen:
            seen.add(x)
            todo.extend(z for (y, z) in links if y == x)
    return False

links = {e for e in links if not reaches(e[0], e[1], e)}

print("digraph layers {")
print('  rankdir=TB; newrank=true; ranksep=0.35; nodesep=0.15;')
print('  node [shape=box, fontname="sans-serif", fontsize=11, height=0.3];')
print('  graph [fontname="sans-serif", fontsize=13, labeljust=l];')
print('  edge [color="#777777", arrowsize=0.6];')
members = {}
for layer in reversed(LAYERS):  # top of the picture: nodes; bottom: base
    names = sorted(l for l in keep.values() if defined[l] == layer)
    if not names:
        continue
    members[layer] = names
    print(f'  subgraph cluster_{layer} {{ label="{layer}"; style=rounded; color="#3366aa";')
    print(f'    "_{layer}" [style=invis, shape=point, width=0, height=0];')
    for n in names:
        shape = "ellipse" if layer == "nodes" else "box"
        print(f'    "{n}" [shape={shape}];')
    print("  }")
for a, b in sorted(links):
    print(f'  "{a}" -> "{b}";')
# Invisible edges stack the layers: every target of a layer sits above the next layer down.
order = list(members)
for upper, lower in zip(order, order[1:]):
    for n in members[upper]:
        print(f'  "_{upper}" -> "{n}" [style=invis];')
        print(f'  "{n}" -> "_{lower}" [style=invis];')
for n in members[order[-1]]:
    print(f'  "_{order[-1]}" -> "{n}" [style=invis];')
print("}")
EOF

dot -Tsvg "$tmp/layers.dot" -o "$out"
echo "gen-architecture: wrote $out"
