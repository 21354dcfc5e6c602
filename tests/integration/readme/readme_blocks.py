#!/usr/bin/env python3
"""Every shell command block of README.md runs as written (docs/tests.md, "README blocks").

A block is a fenced block (```sh, ```bash, ```shell) or an indented code block (4 spaces after
a blank line, the line before it not part of a list). Each runs in a fresh temporary folder
that holds `build` (the build directory, HVT_BUILD_DIR or --build) and `launch-scripts` (the
repository's scripts), with every `build/nodes/*` folder and the scripts on PATH, in its own
network namespace (`unshare -n`, loopback up) so its DDS traffic meets nobody else's, under
`bash` with `set -e`, bounded in time. It passes when the block and every process it started
in the background exit 0 and nothing it started is still running at its end.

A marker in an HTML comment on the nearest non-blank line before the block (its own line, or
the end of the sentence that introduces the block) changes that:

    <!-- readme-test: skip (REASON) -->           not run (the reason is printed)
    <!-- readme-test: replace OLD => NEW (REASON) -->  run with OLD replaced by NEW

A marker without a reason, an unknown marker or one no block follows fails the test.
Exit 0: every block passed; 1: a block failed; 77: no network namespace can be made here.
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

MARKER = re.compile(r"<!--\s*readme-test:(.*?)-->")
SKIP = re.compile(r"^\s*skip\s+\((.+)\)\s*$")
REPLACE = re.compile(r"^\s*replace\s+(.+?)\s+=>\s+(.+?)\s+\((.+)\)\s*$")
LIST_ITEM = re.compile(r"^\s*([*+-]|\d+[.)])\s")


class Block:
    def __init__(self, line, text):
        self.line = line  # 1-based line of the block's first command line
        self.text = text
        self.skip = None
        self.replacements = []


def markers_of(line, where, errors):
    """The markers on one line: [('skip', reason) | ('replace', old, new, reason)]."""
    found = []
    for body in MARKER.findall(line):
        if m := SKIP.match(body):
            found.append(("skip", m.group(1).strip()))
        elif m := REPLACE.match(body):
            found.append(("replace", m.group(1), m.group(2), m.group(3).strip()))
        else:
            errors.append(f"{where}: marker '<!-- readme-test:{body}-->' is neither "
                          "'skip (REASON)' nor 'replace OLD => NEW (REASON)'")
    return found


def extract(lines):
    """(blocks, errors): every shell block of the file with its markers applied."""
    blocks, errors, used = [], [], set()

    def attach(block, before):
        """Markers on the nearest non-blank line before index `before`."""
        j = before - 1
        while j >= 0 and not lines[j].strip():
            j -= 1
        if j < 0:
            return
        for m in markers_of(lines[j], f"README.md:{j + 1}", errors):
            used.add(j)
            if m[0] == "skip":
                block.skip = m[1]
            else:
                block.replacements.append(m[1:])

    i, n = 0, len(lines)
    while i < n:
        line = lines[i]
        fence = re.match(r"^(\s*)(```+|~~~+)\s*([A-Za-z]*)", line)
        if fence:
            close = fence.group(2)
            lang = fence.group(3).lower()
            j = i + 1
            while j < n and not lines[j].strip().startswith(close):
                j += 1
            if lang in ("sh", "bash", "shell"):
                b = Block(i + 2, "".join(lines[i + 1:j]))
                attach(b, i)
                blocks.append(b)
            i = j + 1
            continue
        prev = lines[i - 1] if i > 0 else "\n"
        if line.startswith("    ") and line.strip() and not prev.strip():
            # The paragraph before the blank line must not be a list item (a continuation).
            k = i - 1
            while k >= 0 and not lines[k].strip():
                k -= 1
            p = k
            while p >= 0 and lines[p].strip() and not lines[p].startswith(" "):
                p -= 1
            in_list = k >= 0 and (lines[k].startswith(" ") or
                                  (p + 1 <= k and LIST_ITEM.match(lines[p + 1])))
            j = i
            while j < n and (lines[j].startswith("    ") or not lines[j].strip()):
                j += 1
            if not in_list:
                text = "".join(l[4:] if l.startswith("    ") else l for l in lines[i:j])
                b = Block(i + 1, text.rstrip("\n") + "\n")
                attach(b, i)
                blocks.append(b)
            i = j
            continue
        i += 1
    for j, l in enumerate(lines):
        if MARKER.search(l) and j not in used:
            errors.append(f"README.md:{j + 1}: a readme-test marker no block follows")
    return blocks, errors


# After the block: the status of every process it started with '&' (recorded by a DEBUG trap
# from $!), so a background command that failed fails the block.
PROLOGUE = r"""set -e
__hvt_bg=""
trap 'case " $__hvt_bg " in *" $! "*) ;; *) [ -n "$!" ] && __hvt_bg="$__hvt_bg $!" ;; esac' DEBUG
"""
EPILOGUE = r"""
trap - DEBUG
__hvt_rc=0
for __hvt_p in $__hvt_bg; do
  wait "$__hvt_p" || { __hvt_r=$?; echo "readme-test: background process $__hvt_p exited $__hvt_r" >&2; __hvt_rc=$__hvt_r; }
done
exit $__hvt_rc
"""


def can_unshare():
    try:
        return subprocess.run(["unshare", "-n", "true"], capture_output=True,
                              timeout=20).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


def run_block(b, source, build, timeout):
    text = b.text
    for old, new, _ in b.replacements:
        if old not in text:
            return False, f"marker: '{old}' is not in the block", 0.0
        text = text.replace(old, new)
    work = tempfile.mkdtemp(prefix="readme-block-")
    os.symlink(build, os.path.join(work, "build"))
    os.symlink(os.path.join(source, "launch-scripts"), os.path.join(work, "launch-scripts"))
    with open(os.path.join(work, ".block.sh"), "w") as f:
        f.write(PROLOGUE + text + EPILOGUE)
    env = dict(os.environ)
    nodes = os.path.join(build, "nodes")
    dirs = [os.path.join(nodes, d) for d in sorted(os.listdir(nodes))
            if os.path.isdir(os.path.join(nodes, d))]
    env["PATH"] = os.pathsep.join(dirs + [os.path.join(source, "launch-scripts"),
                                          env.get("PATH", "/usr/bin:/bin")])
    env["HVT_BUILD_DIR"] = build
    log = os.path.join(work, ".block.log")
    t0 = time.monotonic()
    with open(log, "w") as out:
        p = subprocess.Popen(
            ["unshare", "-n", "bash", "-c", "ip link set lo up && exec bash .block.sh"],
            cwd=work, env=env, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            start_new_session=True)
        try:
            rc = p.wait(timeout=timeout)
            why = None if rc == 0 else f"exit code {rc}"
        except subprocess.TimeoutExpired:
            why = f"still running after {timeout:g} s"
        # Anything the block left running is a failure too (and is ended here).
        try:
            os.killpg(p.pid, 0)
            leftover = True
        except ProcessLookupError:
            leftover = False
        if leftover:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        p.wait()
    elapsed = time.monotonic() - t0
    if why is None and leftover:
        why = "it left processes running"
    with open(log, errors="replace") as f:
        output = f.read()
    if why is None:
        shutil.rmtree(work, ignore_errors=True)
        return True, output, elapsed
    return False, f"{why} (folder {work})\n{output[-6000:]}", elapsed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--source", default=os.path.normpath(os.path.join(here, "..", "..", "..")))
    ap.add_argument("--build", default=os.environ.get("HVT_BUILD_DIR"))
    ap.add_argument("--readme", help="default: SOURCE/README.md")
    ap.add_argument("--timeout", type=float, default=150.0, help="per block [s]")
    ap.add_argument("--only", type=int, help="run only the block starting at this line")
    ap.add_argument("--list", action="store_true", help="print the blocks and their markers")
    ap.add_argument("--verbose", action="store_true", help="print every block's output")
    a = ap.parse_args()
    source = os.path.abspath(a.source)
    build = os.path.abspath(a.build or os.path.join(source, "build"))
    readme = a.readme or os.path.join(source, "README.md")
    with open(readme, encoding="utf-8") as f:
        lines = f.readlines()
    blocks, errors = extract(lines)
    for e in errors:
        print(f"readme-test: {e}", file=sys.stderr)
    if a.list:
        for b in blocks:
            tag = f"skip ({b.skip})" if b.skip else "run" + "".join(
                f", replace {o} => {n} ({r})" for o, n, r in b.replacements)
            print(f"--- README.md:{b.line}: {tag}\n{b.text}", end="")
        return 1 if errors else 0
    if errors:
        return 1
    if not blocks:
        print("readme-test: no shell block found in README.md", file=sys.stderr)
        return 1
    if not os.path.isdir(os.path.join(build, "nodes")):
        print(f"readme-test: {build} is not a build directory (--build or HVT_BUILD_DIR)",
              file=sys.stderr)
        return 2
    if not can_unshare():
        print("readme-test: no network namespace can be made here (unshare -n needs root); "
              "skipping", file=sys.stderr)
        return 77
    failed = 0
    for b in blocks:
        if a.only and b.line != a.only:
            continue
        if b.skip:
            print(f"README.md:{b.line}: skipped: {b.skip}", flush=True)
            continue
        ok, detail, s = run_block(b, source, build, a.timeout)
        subs = "".join(f" (with {n} for {o}: {r})" for o, n, r in b.replacements)
        if ok:
            print(f"README.md:{b.line}: ok in {s:.1f} s{subs}", flush=True)
            if a.verbose:
                print(detail, flush=True)
        else:
            failed += 1
            print(f"README.md:{b.line}: FAILED{subs}: {detail}", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
