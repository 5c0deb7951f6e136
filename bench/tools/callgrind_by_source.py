#!/usr/bin/env python3
"""Charges every instruction of one function in a callgrind profile to the first
function of ours in its inlining chain, so that a function into which everything is
inlined (`drive_avx2`) can be split by source.

    cargo build --profile bench --example lanes_cases -p upright
    UPRIGHT_LANES=avx2 valgrind --tool=callgrind --dump-instr=yes \\
        --callgrind-out-file=cg.out target/release/examples/lanes_cases avx2 8 4000 gentle
    python3 bench/tools/callgrind_by_source.py cg.out target/release/examples/lanes_cases drive_avx2

The binary needs line tables: build it with `--profile bench` (a later `--release`
build writes the same path without them). Needs `addr2line` (binutils).

Counts only the function's own instructions (not those of functions it calls).
Frames in the vector and mask helpers and in the standard library are skipped, so
an operator's instructions go to the line of ours that used it.
"""
import collections
import re
import subprocess
import sys

HELPERS = ("vector.rs", "mask.rs", "real.rs", "/rustc/", "core/src")


def own_costs(path, binary, function):
    """Instruction address -> Ir for `function`'s own instructions in `binary`."""
    names = {"ob": {}, "fn": {}}
    ob = fn = None
    addr = 0
    skip = False
    cost = collections.Counter()

    def name(kind, text):
        m = re.match(r"\((\d+)\)(?: (.*))?", text)
        if m.group(2):
            names[kind][m.group(1)] = m.group(2)
        return names[kind].get(m.group(1))

    for raw in open(path):
        raw = raw.rstrip("\n")
        if not raw:
            continue
        if raw.startswith("ob="):
            ob = name("ob", raw[3:])
        elif raw.startswith("fn="):
            fn = name("fn", raw[3:])
        elif raw.startswith(("cob=", "cfn=")):
            name("ob" if raw.startswith("cob=") else "fn", raw[4:])
        elif raw.startswith("calls="):
            skip = True  # the next line is the call's inclusive cost
        elif raw[0] in "0123456789+-*":
            tok = raw.split()
            a = tok[0]
            if a == "*":
                pass
            elif a[0] == "+":
                addr += int(a[1:], 0)
            elif a[0] == "-":
                addr -= int(a[1:], 0)
            else:
                addr = int(a, 0)
            if skip:
                skip = False
                continue
            if ob and binary.split("/")[-1] in ob and fn and function in fn:
                cost[addr] += int(tok[-1])
    return cost


def chains(binary, addrs):
    """Address -> [(function, file:line)], innermost first."""
    out = subprocess.run(
        ["addr2line", "-a", "-i", "-f", "-C", "-e", binary] + [hex(a) for a in addrs],
        capture_output=True, text=True, check=True,
    ).stdout.splitlines()
    result, cur, i = {}, None, 0
    while i < len(out):
        if out[i].startswith("0x"):
            cur = int(out[i], 16)
            result[cur] = []
            i += 1
            continue
        result[cur].append((out[i], out[i + 1] if i + 1 < len(out) else "?"))
        i += 2
    return result


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    path, binary, function = sys.argv[1:]
    cost = own_costs(path, binary, function)
    total = sum(cost.values())
    if total == 0:
        sys.exit(f"no instructions of {function} in {binary} found in {path}")
    by_function, by_file = collections.Counter(), collections.Counter()
    for a, frames in chains(binary, sorted(cost)).items():
        key, file = "?", "?"
        for f, loc in frames:
            if not any(h in loc for h in HELPERS):
                file = loc.split("/")[-1].split(":")[0]
                short = re.sub(r"<.*?>|::\{\{closure\}\}", "", f).split("::")[-1]
                key = f"{file} {short}"
                break
        by_function[key] += cost[a]
        by_file[file] += cost[a]
    print(f"{function}: {total} own instructions")
    for k, v in by_function.most_common(40):
        print(f"{100 * v / total:6.2f}%  {k}")
    print("--- by file")
    for k, v in by_file.most_common():
        print(f"{100 * v / total:6.2f}%  {k}")


if __name__ == "__main__":
    main()
