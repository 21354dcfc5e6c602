#!/usr/bin/env python3
"""Markdown table of training_bench's thesis §4.3.3 runs (fvl_pause_play.<task>.<mode>).

    table_from_json.py BENCH.json                  print the table
    table_from_json.py BENCH.json --check FILE     exit 1 unless FILE holds exactly this table
                                                   between the markers below

Every column is deterministic (fixed seed, virtual 1 ms ticks); the step-cost figures, which
are wall-clock times, are left out. Bad input: one line on stderr, exit code 2.
"""
import argparse
import json
import sys

BEGIN = "<!-- table_from_json.py: begin (generated from training_bench --json; do not edit) -->"
END = "<!-- table_from_json.py: end -->"

TASKS = [("button", "button"), ("drilling", "drilling")]
MODES = [
    ("feedforward", "feed-forward"),
    ("pauseplay", "pause/play"),
    ("pauseplay_student_ref", "pause/play, student on α·v_t,ref"),
]
# (JSON field, header, format)
COLUMNS = [
    ("squared_error", "squared error [N²s]", "{:.1f}"),
    ("duration_s", "duration [s]", "{:.2f}"),
    ("end_force_N", "end force f_s [N]", "{:.1f}"),
    ("end_trainer_force_N", "end force f_t [N]", "{:.1f}"),
    ("paused_s", "paused [s]", "{:.2f}"),
    ("pauses", "pauses (ended by the student)", None),
    ("pause_error_change_N", "error change over a pause [N]", "{:+.1f}"),
]


def fail(msg):
    print("table_from_json.py: " + msg, file=sys.stderr)
    sys.exit(2)


def table(bench, source):
    lines = [
        "| task / mode | " + " | ".join(c[1] for c in COLUMNS) + " |",
        "|---" * (len(COLUMNS) + 1) + "|",
    ]
    for task, task_name in TASKS:
        for mode, mode_name in MODES:
            key = "fvl_pause_play.{}.{}".format(task, mode)
            run = bench.get(key)
            if not isinstance(run, dict):
                fail("{}: key '{}' is missing (accepted: training_bench --json output)".format(
                    source, key))
            cells = []
            for field, _, fmt in COLUMNS:
                if field == "pauses":
                    need = ("pauses", "pauses_ended_by_student")
                else:
                    need = (field,)
                for f in need:
                    if not isinstance(run.get(f), (int, float)) or isinstance(run.get(f), bool):
                        fail("{}: {}.{} is missing or not a number".format(source, key, f))
                if field == "pauses":
                    if mode == "feedforward":
                        cells.append("–")
                    else:
                        cells.append("{} ({})".format(run["pauses"], run["pauses_ended_by_student"]))
                elif field == "pause_error_change_N" and run["pauses"] == 0:
                    cells.append("–")
                else:
                    cells.append(fmt.format(run[field]))
            lines.append("| {} {} | {} |".format(task_name, mode_name, " | ".join(cells)))
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json", help="training_bench --json FILE")
    ap.add_argument("--check", metavar="FILE",
                    help="compare with the table between the markers in FILE")
    a = ap.parse_args()
    try:
        with open(a.json, encoding="utf-8") as f:
            bench = json.load(f)
    except OSError as e:
        fail("{}: cannot read ({})".format(a.json, e.strerror))
    except json.JSONDecodeError as e:
        fail("{}: line {}: not JSON ({})".format(a.json, e.lineno, e.msg))
    if not isinstance(bench, dict):
        fail("{}: not a JSON object (accepted: training_bench --json output)".format(a.json))
    text = table(bench, a.json)
    if not a.check:
        sys.stdout.write(text)
        return 0
    try:
        with open(a.check, encoding="utf-8") as f:
            doc = f.read()
    except OSError as e:
        fail("{}: cannot read ({})".format(a.check, e.strerror))
    if doc.count(BEGIN) != 1 or doc.count(END) != 1 or doc.index(BEGIN) > doc.index(END):
        fail("{}: needs exactly one '{}' line followed by one '{}' line".format(a.check, BEGIN, END))
    have = doc[doc.index(BEGIN) + len(BEGIN):doc.index(END)].strip("\n") + "\n"
    if have != text:
        print("table_from_json.py: {}: the table differs from the bench's figures; "
              "regenerate it with: table_from_json.py BENCH.json".format(a.check), file=sys.stderr)
        for i, (h, t) in enumerate(zip(have.splitlines() + [""] * 20, text.splitlines())):
            if h != t:
                print("  row {}: README: {}\n          bench:  {}".format(i + 1, h, t),
                      file=sys.stderr)
        return 1
    print("{}: table matches {}".format(a.check, a.json))
    return 0


if __name__ == "__main__":
    sys.exit(main())
