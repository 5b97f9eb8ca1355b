#!/usr/bin/env python3
"""Tests of scripts/panic-sites.py --check on a made-up ELF: stand-ins for llvm-objdump and
llvm-addr2line print a small disassembly and the inlined source chain of each call, so each
case below is a firmware whose panic sites are known. The case the allowlist must refuse is a
new panic that addr2line places at `gjk.rs:0`, like a listed one, in another function or in
the same one. Standard library only: CI runs it with the system python3.

usage: python3 scripts/panic-sites-test.py
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "panic-sites.py")
GJK = "/root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f/parry2d-0.25.3/src/query/gjk/gjk.rs"
RESULT_KEY = ("parry2d-0.25.3/src/query/gjk/gjk.rs:0 in parry2d::query::gjk::gjk::result"
              " -> core::panicking::panic_bounds_check")

# Both stand-ins read the made-up firmware from the JSON file named by this variable.
FAKE_TOOL = """#!/usr/bin/env python3
import json, os, sys
elf = json.load(open(os.environ["FAKE_ELF"]))
if "-d" in sys.argv:
    print("\\n".join(elf["disassembly"]))
else:
    for function, location in elf["chains"][sys.argv[-1]]:
        print(function)
        print(location)
"""


def firmware(calls):
    """A made-up firmware: `main` calls each planner function in `calls`, a dict of
    function -> [(address, callee, inlined chain as (function, location) pairs)]."""
    lines = ["00001000 <main>:"]
    lines += [f"    1004:       bl      0x2000 <{f}>" for f in calls]
    lines += ["00001100 <core::panicking::panic_bounds_check>:",
              "    1104:       bl      0x1200 <core::panicking::panic_fmt>",
              "00001180 <core::panicking::panic>:",
              "    1184:       bl      0x1200 <core::panicking::panic_fmt>",
              "00001200 <core::panicking::panic_fmt>:"]
    chains = {}
    for function, sites in calls.items():
        lines.append(f"00002000 <{function}>:")
        for address, callee, chain in sites:
            lines.append(f"    {address:x}:       bl      0x1100 <{callee}>")
            chains[hex(address)] = chain
    return {"disassembly": lines, "chains": chains}


def result_site(address, caller):
    """A bounds check in parry's gjk::result, inlined into `caller`, reported at line 0."""
    return (address, "core::panicking::panic_bounds_check",
            [("parry2d::query::gjk::gjk::result", f"{GJK}:0"), (caller, "/src/core/x.rs:10")])


class CheckTest(unittest.TestCase):
    def run_check(self, calls, allowlist):
        with tempfile.TemporaryDirectory() as tmp:
            tool = os.path.join(tmp, "tool")
            with open(tool, "w") as f:
                f.write(FAKE_TOOL)
            os.chmod(tool, 0o755)
            elf = os.path.join(tmp, "elf.json")
            with open(elf, "w") as f:
                json.dump(firmware(calls), f)
            listed = os.path.join(tmp, "allowlist.txt")
            with open(listed, "w") as f:
                f.write("# made-up allowlist\n" + allowlist)
            run = subprocess.run(
                [sys.executable, SCRIPT, elf, "--check", listed, "--objdump", tool,
                 "--addr2line", tool],
                capture_output=True, text=True, env=dict(os.environ, FAKE_ELF=elf))
            return run.returncode, run.stdout + run.stderr

    def test_listed_sites_pass(self):
        calls = {"budge::clearance::gap": [result_site(0x2004, "budge::clearance::gap")]}
        code, out = self.run_check(calls, f"1  {RESULT_KEY}\n")
        self.assertEqual(code, 0, out)
        self.assertIn("panic_sites 1", out)

    def test_a_new_site_at_line_0_in_another_function_fails(self):
        calls = {"budge::clearance::gap": [
            result_site(0x2004, "budge::clearance::gap"),
            (0x2008, "core::panicking::panic_bounds_check",
             [("parry2d::query::gjk::gjk::closest_points", f"{GJK}:0")]),
        ]}
        code, out = self.run_check(calls, f"1  {RESULT_KEY}\n")
        self.assertEqual(code, 1, out)
        self.assertIn("gjk.rs:0 in parry2d::query::gjk::gjk::closest_points", out)
        self.assertIn("NOT ALLOWLISTED", out)

    def test_a_new_site_at_line_0_in_the_same_function_fails(self):
        # New planner code that inlines gjk::result once more: the same key, one site more.
        calls = {
            "budge::clearance::gap": [result_site(0x2004, "budge::clearance::gap")],
            "budge::policy::new_search": [result_site(0x2010, "budge::policy::new_search")],
        }
        code, out = self.run_check(calls, f"1  {RESULT_KEY}\n")
        self.assertEqual(code, 1, out)
        self.assertIn(f"2 panic site(s) where the allowlist lists 1: {RESULT_KEY}", out)
        code, out = self.run_check(calls, f"2  {RESULT_KEY}\n")
        self.assertEqual(code, 0, out)

    def test_a_site_another_entry_point_fails(self):
        calls = {"budge::clearance::gap": [
            (0x2004, "core::panicking::panic",
             [("parry2d::query::gjk::gjk::result", f"{GJK}:0")]),
        ]}
        code, out = self.run_check(calls, f"1  {RESULT_KEY}\n")
        self.assertEqual(code, 1, out)
        self.assertIn("NOT ALLOWLISTED", out)

    def test_a_listed_site_gone_fails_until_its_count_is_lowered(self):
        calls = {"budge::clearance::gap": [result_site(0x2004, "budge::clearance::gap")]}
        code, out = self.run_check(calls, f"2  {RESULT_KEY}\n")
        self.assertEqual(code, 1, out)
        self.assertIn(f"1 panic site(s) where the allowlist lists 2: {RESULT_KEY}", out)
        code, out = self.run_check({"budge::clearance::gap": []}, f"1  {RESULT_KEY}\n")
        self.assertEqual(code, 1, out)
        self.assertIn(f"no panic site where the allowlist lists 1: {RESULT_KEY}", out)

    def test_a_key_without_a_count_is_refused(self):
        calls = {"budge::clearance::gap": [result_site(0x2004, "budge::clearance::gap")]}
        code, out = self.run_check(calls, f"{RESULT_KEY}\n")
        self.assertEqual(code, 1, out)
        self.assertIn("expected 'N  KEY'", out)


if __name__ == "__main__":
    unittest.main()
