#!/usr/bin/env python3
"""Tests of `module_cycles.py` on small workspaces written to a temporary folder.

Run: python3 scripts/test_module_cycles.py   (or python3 -m unittest discover scripts)
"""

import subprocess
import sys
import tempfile
import textwrap
import unittest
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent / "module_cycles.py"


def run_on(files, members=None):
    """Write a workspace (a root package, or the given member crates) and run the script.

    files maps paths relative to the workspace to their Rust text; returns (status, stdout)."""
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        if members is None:
            manifest = '[package]\nname = "fixture"\nversion = "0.1.0"\nedition = "2024"\n'
        else:
            manifest = f"[workspace]\nmembers = {members!r}\n".replace("'", '"')
            for member in members:
                (root / member).mkdir(parents=True)
                (root / member / "Cargo.toml").write_text(f'[package]\nname = "{member}"\n')
        (root / "Cargo.toml").write_text(manifest)
        for name, text in files.items():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_text(textwrap.dedent(text))
        done = subprocess.run([sys.executable, str(SCRIPT), str(root)],
                              capture_output=True, text=True, check=False)
    return done.returncode, done.stdout


class ModuleCycles(unittest.TestCase):
    """One behaviour of the cycle finder per test."""

    def assert_cycle(self, status, out, chain):
        """The run failed and printed exactly this chain (as its first line)."""
        self.assertEqual(status, 1, out)
        self.assertEqual(out.splitlines()[0], chain, out)

    def assert_no_cycle(self, status, out):
        """The run passed and printed only the summary."""
        self.assertEqual(status, 0, out)
        self.assertTrue(out.startswith("module cycles: 0 in "), out)

    def test_cycle_through_a_re_export(self):
        status, out = run_on({
            "src/lib.rs": "mod a;\nmod b;\npub use b::Thing;\n",
            "src/a.rs": "use crate::Thing;\npub struct A;\n",
            "src/b.rs": "pub struct Thing;\nimpl Thing { fn f(_: crate::a::A) {} }\n",
        })
        self.assert_cycle(status, out, "src/a.rs -> src/b.rs -> src/a.rs")
        self.assertIn("module cycles: 1 in 3 files of 1 crates", out)

    def test_child_using_its_parent_is_no_cycle_alone(self):
        files = {
            "src/lib.rs": "mod parent;\n",
            "src/parent/mod.rs": "mod child;\npub struct X;\n",
            "src/parent/child.rs": "use super::X;\npub struct Y(X);\n",
        }
        self.assert_no_cycle(*run_on(files))
        files["src/parent/mod.rs"] += "use child::Y;\n"
        self.assert_cycle(*run_on(files),
                          "src/parent/child.rs -> src/parent/mod.rs -> src/parent/child.rs")

    def test_crate_path_to_a_re_export_resolves_to_the_defining_file(self):
        status, out = run_on({
            "src/lib.rs": "mod child;\nmod user;\npub use child::Thing;\n",
            "src/child.rs": "pub struct Thing;\nfn f() { crate::user::helper(); }\n",
            "src/user.rs": "pub fn helper() -> crate::Thing { crate::Thing }\n",
        })
        self.assert_cycle(status, out, "src/child.rs -> src/user.rs -> src/child.rs")
        self.assertNotIn("lib.rs", out.splitlines()[0])

    def test_re_export_from_another_crate_is_outside(self):
        self.assert_no_cycle(*run_on({
            "src/lib.rs": "mod a;\npub use other_crate::Thing;\nuse a::A;\n",
            "src/a.rs": "pub struct A(crate::Thing);\n",
        }))

    def test_chains_of_re_exports_and_glob_re_exports(self):
        status, out = run_on({
            "src/lib.rs": "mod mid;\nmod user;\npub use mid::*;\n",
            "src/mid/mod.rs": "mod leaf;\npub use self::leaf::{Deep, Other};\n",
            "src/mid/leaf.rs": "pub struct Deep;\npub struct Other;\nuse crate::user::U;\n",
            "src/user.rs": "use crate::Deep;\npub struct U;\n",
        })
        self.assert_cycle(status, out, "src/mid/leaf.rs -> src/user.rs -> src/mid/leaf.rs")

    def test_module_alias_resolves_through_to_the_item(self):
        status, out = run_on({
            "src/main.rs": "mod closed_loop;\nmod record;\nfn main() {}\n",
            "src/closed_loop/mod.rs": "mod handover;\npub use handover::Handover;\n"
                                      "use crate::record::Event;\n",
            "src/closed_loop/handover.rs": "pub struct Handover;\n",
            "src/record.rs": "use crate::closed_loop;\npub struct Event(closed_loop::Handover);\n",
        })
        self.assert_no_cycle(status, out)  # record.rs uses handover.rs, not closed_loop/mod.rs
        status, out = run_on({
            "src/main.rs": "mod closed_loop;\nmod record;\nfn main() {}\n",
            "src/closed_loop/mod.rs": "pub struct Handover;\nuse crate::record::Event;\n",
            "src/record.rs": "use crate::closed_loop;\npub struct Event(closed_loop::Handover);\n",
        })
        self.assert_cycle(status, out, "src/closed_loop/mod.rs -> src/record.rs -> "
                                       "src/closed_loop/mod.rs")

    def test_comments_and_strings_are_ignored(self):
        self.assert_no_cycle(*run_on({
            "src/lib.rs": "mod a;\nmod b;\n",
            "src/a.rs": '''
                //! See [`crate::b::B`].
                // use crate::b::B;
                /* crate::b::B /* nested */ crate::b::B */
                /// crate::b::B
                pub struct A;
                pub const S: &str = "crate::b::B \\" crate::b::B";
                pub const R: &str = r##"crate::b::B "# crate::b::B"##;
                pub const C: char = '"'; pub fn f<'a>(x: &'a str) -> &'a str { x }
                ''',
            "src/b.rs": "use crate::a::A;\npub struct B(A);\n",
        }))

    def test_cfg_test_items_are_ignored(self):
        self.assert_no_cycle(*run_on({
            "src/lib.rs": "mod a;\nmod b;\n",
            "src/a.rs": """
                pub struct A;
                #[cfg(test)]
                mod tests {
                    use crate::b::B;
                    fn t() { let _ = crate::b::B; }
                }
                #[cfg(test)]
                mod more;
                #[cfg(test)]
                fn helper() -> crate::b::B { crate::b::B }
                """,
            "src/a/more.rs": "use crate::b::B;\n",
            "src/b.rs": "use crate::a::A;\npub struct B;\nfn f(_: A) {}\n",
        }))

    def test_workspace_members_are_separate_crates(self):
        status, out = run_on({
            "one/src/lib.rs": "mod x;\nmod y;\n",
            "one/src/x.rs": "pub struct X(crate::y::Y);\n",
            "one/src/y.rs": "pub struct Y;\n",
            "two/src/main.rs": "mod p;\nfn main() {}\n",
            "two/src/p.rs": "pub fn p() {}\n",
        }, members=["one", "two"])
        self.assert_no_cycle(status, out)
        self.assertIn("module cycles: 0 in 5 files of 2 crates", out)


if __name__ == "__main__":
    unittest.main()
