#!/usr/bin/env python3
"""Tests of `feature_unification.py`'s comparison, on `cargo tree` output written here.

Run: python3 scripts/test_feature_unification.py   (or python3 -m unittest discover scripts)
"""

import sys
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from feature_unification import differences, parse  # noqa: E402

FULL_TARGET = parse("indexmap v2.14.2|default,serde,std\nlog v0.4.35|std (*)\noodwatch v0.1.0 (/w)|default\n")
FULL_ALL = parse("indexmap v2.14.2|default,serde,std\nindexmap v2.14.2|default,std\n"
                 "log v0.4.35|std\nsyn v2.0.119 (proc-macro)|full,visit-mut\n")


class Differences(unittest.TestCase):
    def test_equal_features_pass(self):
        lean_target = parse("indexmap v2.14.2|default,serde,std\nlog v0.4.35|std\noodwatch v0.1.0 (/w)|\n")
        lean_all = parse("indexmap v2.14.2|default,serde,std\nsyn v2.0.119|full,visit-mut\n")
        self.assertEqual(differences(lean_target, FULL_TARGET, lean_all, FULL_ALL), [])

    def test_a_target_feature_the_lean_build_lacks_is_named(self):
        # The lean set is the default build's host-side one: only an exact
        # comparison of the target side tells them apart.
        lean_target = parse("indexmap v2.14.2|default,std\nlog v0.4.35|std\n")
        found = differences(lean_target, FULL_TARGET, parse(""), FULL_ALL)
        self.assertEqual(len(found), 1)
        self.assertIn("indexmap v2.14.2", found[0])
        self.assertIn("add ['serde'] under [dependencies]", found[0])

    def test_a_build_side_feature_the_lean_build_lacks_is_named(self):
        lean_all = parse("syn v2.0.119 (proc-macro)|full\n")
        found = differences(parse(""), FULL_TARGET, lean_all, FULL_ALL)
        self.assertEqual(len(found), 1)
        self.assertIn("syn v2.0.119 (build side)", found[0])

    def test_a_build_side_feature_of_a_package_on_both_sides_is_named(self):
        # serde is a target dependency and a build script's: its host-side set is
        # checked too, not only its target-side one.
        full_target = parse("serde v1.0.230|rc,std\n")
        full_all = parse("serde v1.0.230|rc,std\nserde v1.0.230|derive,std\n")
        lean_target = parse("serde v1.0.230|rc,std\n")
        lean_all = parse("serde v1.0.230|rc,std\nserde v1.0.230|std\n")
        found = differences(lean_target, full_target, lean_all, full_all)
        self.assertEqual(len(found), 1)
        self.assertIn("serde v1.0.230 (build side)", found[0])


if __name__ == "__main__":
    unittest.main()
