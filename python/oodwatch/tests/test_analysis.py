import numpy as np
import pytest

import oodwatch

F = oodwatch.Mixture([(0.7, 0.5, 0.2), (0.3, 1.5, 0.6)])
G = oodwatch.Gaussian(2.5, 0.8)


def test_fit_chooses_two_components_for_two_modes():
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.normal(0.0, 0.3, 3000), rng.normal(3.0, 0.5, 2000)])
    m = oodwatch.fit(x, max_k=4)
    assert m.k == 2
    assert [row["k"] for row in m.bic_table] == [1, 2, 3, 4]
    best = min(m.bic_table, key=lambda row: row["bic"])
    assert best["k"] == 2
    means = sorted(c[1] for c in m.components)
    assert means == pytest.approx([0.0, 3.0], abs=0.05)


def test_calibrated_threshold_gives_its_mtfa():
    cal = oodwatch.calibrate("mix", F, G, mtfa=200, trials=2000)
    assert cal["target"] == 200
    assert abs(cal["mtfa"]["mean"] - 200) < 4 * cal["mtfa"]["stderr"] + 5
    ev = oodwatch.evaluate("mix", F, G, threshold=cal["threshold"], trials=2000)
    assert ev["mtfa"]["mean"] > ev["wadd"]["mean"] > 0


def test_empirical_laws_resample_values():
    rng = np.random.default_rng(5)
    values = rng.normal(0.5, 0.2, 5000)
    ev = oodwatch.evaluate(
        "single", F, G, threshold=4.0, trials=500, actual_pre=values, actual_post=values + 2.0
    )
    assert ev["wadd"]["mean"] < ev["mtfa"]["mean"]
    with pytest.raises(ValueError):
        oodwatch.evaluate("single", F, G, threshold=4.0, actual_pre=[])


def test_moments_follow_the_paper_s_criterion():
    m = oodwatch.moments(F, oodwatch.Mixture([(1.0, 2.5, 0.8)]))
    for kind in ("mix", "sinmix", "single", "robust"):
        assert m[kind]["pre_mean"]["value"] < 0 < m[kind]["post_mean"]["value"]
        assert m[kind]["correct"]
    assert m["kl"]["g_f"]["value"] > 0


# The same numbers as the command line for the same seeds.


def test_evaluate_matches_the_command_line(cli):
    spec = F.spec
    got = oodwatch.evaluate("sinmix", F, G, threshold=6.0, trials=3000, seed=7)
    want = cli(
        "evaluate", "--detector", "sinmix", "--pre", spec, "--post", "normal:2.5,0.8",
        "--threshold", "6", "--trials", "3000", "--seed", "7",
    )
    for key in ("mtfa", "wadd"):
        assert got[key]["mean"] == want[key]["mean"]
        assert got[key]["censored"] == want[key]["censored"]


def test_calibrate_matches_the_command_line(cli):
    got = oodwatch.calibrate("robust", F, mtfa=300, trials=2000, seed=3, kappa="0.5sd")
    want = cli(
        "calibrate", "--detector", "robust", "--pre", F.spec, "--kappa", "0.5sd",
        "--mtfa", "300", "--trials", "2000", "--seed", "3",
    )
    assert got["threshold"] == want["threshold"]
    assert got["mtfa"]["mean"] == want["mtfa"]["mean"]


def test_fit_matches_the_command_line(cli, tmp_path):
    rng = np.random.default_rng(11)
    x = np.concatenate([rng.normal(1.0, 0.2, 700), rng.normal(2.0, 0.4, 300)])
    path = tmp_path / "errors.txt"
    path.write_text("".join(f"{float(v)!r}\n" for v in x))
    got = oodwatch.fit(x, max_k=3)
    want = cli("fit", "--input", str(path), "--max-k", "3")
    assert got.spec == want["model"]
    assert [r["bic"] for r in got.bic_table] == [c["bic"] for c in want["candidates"]]


def test_moments_match_the_command_line(cli):
    got = oodwatch.moments(F, G)
    want = cli("moments", "--pre", F.spec, "--post", "normal:2.5,0.8")
    for row in want["detectors"]:
        mine = got[row["detector"]]
        assert mine["pre_mean"]["value"] == row["pre_mean"]["value"]
        assert mine["post_variance"]["value"] == row["post_variance"]["value"]
        assert mine["correct"] == row["correct"]
