#!/usr/bin/env python3
"""Lists the panic sites left in a firmware ELF (normal panic handler build).

A panic site is a call, from code outside core's panic machinery, to a function that reaches
`core::panicking::panic_fmt`. Each site is printed with its inlined source chain
(llvm-addr2line -i), so the branch can be traced back to the line that keeps it.

usage: panic-sites.py ELF [--check ALLOWLIST] [--objdump BIN] [--addr2line BIN]

Each site gets a key: the innermost source frame outside Rust's own library, with the
registry prefix cut, the function that frame belongs to (hash cut) and the panic entry point
called, e.g. `parry2d-0.25.3/src/query/gjk/gjk.rs:407 in parry2d::query::gjk::gjk::closest_points
-> core::panicking::panic`. Keying by function and entry point, not only by file and line, keeps
a key such as `gjk.rs:0` (addr2line's line for code merged across lines) from admitting a new
panic elsewhere; counting the sites per key keeps it from admitting a new one in the same
function (new code that inlines `gjk::result` once more, say).
With --check, ALLOWLIST lists each key with its number of sites, `N  KEY` a line (`#`
comments): the exit code is 1 when a key is not listed or has more or fewer sites than listed
(fewer: lower the count, so that it admits no new one).
The count is the last line: `panic_sites N`.
"""
import os
import re
import subprocess
import sys
from collections import defaultdict

# Project files are keyed relative to the checkout, wherever it is.
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    elf = args[0]
    objdump = "llvm-objdump"
    addr2line = "llvm-addr2line"
    if "--objdump" in args:
        objdump = args[args.index("--objdump") + 1]
    if "--addr2line" in args:
        addr2line = args[args.index("--addr2line") + 1]
    dis = subprocess.run([objdump, "-d", "--demangle", "--no-show-raw-insn", elf],
                         check=True, capture_output=True, text=True).stdout
    func_re = re.compile(r"^([0-9a-f]+) <(.*)>:$")
    call_re = re.compile(r"^\s*([0-9a-f]+):\s+(bl|b\.w|b|blx)\s+0x[0-9a-f]+ <(.*?)(\+0x[0-9a-f]+)?>")
    calls = defaultdict(list)  # caller -> [(addr, callee)]
    current = None
    for line in dis.splitlines():
        m = func_re.match(line)
        if m:
            # ARM mapping symbols ($t, $d, $t.1) mark code/data inside a function.
            if not m.group(2).startswith("$"):
                current = m.group(2)
            continue
        m = call_re.match(line)
        if m and current is not None:
            callee = m.group(3)
            if callee != current:
                calls[current].append((int(m.group(1), 16), callee))
    # Functions that reach panic_fmt.
    panicky = {"core::panicking::panic_fmt"}
    changed = True
    while changed:
        changed = False
        for caller, cs in calls.items():
            if caller not in panicky and any(c in panicky for _, c in cs):
                panicky.add(caller)
                changed = True
    machinery = re.compile(r"^(core::panicking::|core::fmt::|core::slice::index::|"
                           r"core::option::|core::result::|core::cell::panic|"
                           r"core::str::slice_error|core::str::.*fail|__rustc::rust_begin_unwind|"
                           r"<core::fmt|<&T as core::fmt|core::unicode)")
    # Walk the call graph from the reset handler, not into panic machinery: every call from
    # a reached function into a machinery function that reaches panic_fmt is a panic site.
    roots = [f for f in calls if f in ("__stext", "Reset", "main")
             or f.startswith("budge_firmware::")]
    reached = set(roots)
    stack = list(roots)
    while stack:
        f = stack.pop()
        for _, c in calls.get(f, []):
            if c not in reached and not machinery.match(c):
                reached.add(c)
                stack.append(c)
    sites = [(addr, caller, callee)
             for caller in reached
             for addr, callee in calls.get(caller, [])
             if callee in panicky and machinery.match(callee)]
    allowed = None
    if "--check" in args:
        allowed = read_allowlist(args[args.index("--check") + 1])
    unlisted = []
    found = defaultdict(int)
    for addr, caller, callee in sorted(sites):
        chain = subprocess.run([addr2line, "-e", elf, "-i", "-f", "-C", hex(addr)],
                               check=True, capture_output=True, text=True).stdout.strip().splitlines()
        frames = [(chain[i], chain[i + 1]) for i in range(0, len(chain) - 1, 2)]
        own = [f for f in frames if not f[1].startswith("/rustc/")]
        function, location = own[0] if own else frames[0] if frames else ("?", "?")
        location = re.sub(r"^.*/registry/src/[^/]+/", "", location).removeprefix(REPO + "/")
        function = re.sub(r"::h[0-9a-f]{16}$", "", function)
        # Legacy-mangled names addr2line leaves half demangled (impl blocks).
        for code, text in (("_$LT$", "<"), ("$LT$", "<"), ("$GT$", ">"), ("$u20$", " "), ("$C$", ","), ("..", "::")):
            function = function.replace(code, text)
        key = f"{location} in {function} -> {callee}"
        found[key] += 1
        mark = ""
        if allowed is not None and key not in allowed:
            unlisted.append(key)
            mark = "  NOT ALLOWLISTED"
        print(f"{addr:#010x} {callee}  in  {caller[:90]}{mark}")
        print(f"    key {key}")
        for i in range(0, len(chain) - 1, 2):
            print(f"    {chain[i + 1]}  ({chain[i][:100]})")
    print(f"panic_sites {len(sites)}")
    failed = False
    if unlisted:
        print(f"{len(unlisted)} panic site(s) not in the allowlist: {sorted(set(unlisted))}")
        failed = True
    for key, count in sorted((allowed or {}).items()):
        if key in found and found[key] != count:
            print(f"{found[key]} panic site(s) where the allowlist lists {count}: {key}")
            failed = True
        elif key not in found:
            print(f"no panic site where the allowlist lists {count}: {key}")
            failed = True
    if failed:
        sys.exit(1)


def read_allowlist(path):
    """{key: number of sites} from `N  KEY` lines; exits naming a malformed or repeated line."""
    allowed = {}
    with open(path) as f:
        for number, line in enumerate(f, start=1):
            entry = line.split("#")[0].strip()
            if not entry:
                continue
            m = re.match(r"^(\d+)\s+(\S.*)$", entry)
            if not m or int(m.group(1)) == 0:
                sys.exit(f"{path}:{number}: expected 'N  KEY' (N sites, N >= 1): {entry!r}")
            key = m.group(2)
            if key in allowed:
                sys.exit(f"{path}:{number}: key listed twice: {key}")
            allowed[key] = int(m.group(1))
    return allowed


if __name__ == "__main__":
    main()
