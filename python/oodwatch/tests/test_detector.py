import numpy as np
import pytest

import oodwatch

F = oodwatch.Mixture([(0.7, 0.5, 0.2), (0.3, 1.5, 0.6)])
G = oodwatch.Mixture([(0.5, 2.0, 0.4), (0.5, 3.5, 1.0)])


def stream(seed=1, n=2000):
    rng = np.random.default_rng(seed)
    pre = np.where(rng.random(n) < 0.7, rng.normal(0.5, 0.2, n), rng.normal(1.5, 0.6, n))
    post = rng.normal(3.0, 1.0, n)
    return np.concatenate([pre, post])


@pytest.mark.parametrize("kind", oodwatch.KINDS)
def test_run_equals_update_sample_by_sample(kind):
    x = stream()
    one = oodwatch.Detector(kind, pre=F, post=G, threshold=8.0)
    expected, alarms = [], []
    for v in x:
        alarms.append(one.update(v))
        expected.append(one.statistic)
    many = oodwatch.Detector(kind, pre=F, post=G, threshold=8.0)
    got = many.run(x)
    assert got.dtype == np.float64 and got.shape == x.shape
    np.testing.assert_array_equal(got, np.array(expected))
    assert many.statistic == one.statistic
    assert many.drift_detected == alarms[-1]


def test_a_change_is_detected_and_reset_starts_again():
    d = oodwatch.Detector("mix", pre=F, post=G, threshold=10.0)
    stats = d.run(stream())
    first = int(np.argmax(stats >= 10.0))
    assert 2000 <= first < 2050
    assert d.drift_detected
    d.reset()
    assert d.statistic == 0.0 and not d.drift_detected


def test_run_takes_lists_integers_and_strided_arrays():
    x = stream()
    d = oodwatch.Detector("single", pre=F, post=G, threshold=5.0)
    strided = d.run(x[::2])
    d.reset()
    np.testing.assert_array_equal(d.run(np.ascontiguousarray(x[::2])), strided)
    d.reset()
    np.testing.assert_array_equal(
        d.run([0, 1, 3]), oodwatch.Detector("single", pre=F, post=G, threshold=5.0).run(
            np.array([0.0, 1.0, 3.0])
        )
    )


def test_non_finite_samples_are_skipped():
    d = oodwatch.Detector("robust", pre=F, threshold=5.0, kappa="0.5sd")
    d.update(2.0)
    before = d.statistic
    assert not d.update(float("nan"))
    assert d.statistic == before and d.skipped == 1


def test_bad_arguments_raise_value_errors():
    with pytest.raises(ValueError, match="post is required by the mix detector"):
        oodwatch.Detector("mix", pre=F, threshold=1.0)
    with pytest.raises(ValueError, match="unknown detector"):
        oodwatch.Detector("cusum", pre=F, post=G, threshold=1.0)
    with pytest.raises(ValueError, match="kappa"):
        oodwatch.Detector("robust", pre=F, threshold=1.0, kappa=-1.0)
    with pytest.raises(ValueError):
        oodwatch.Detector("zscore", pre=F, threshold=1.0, window=1)


def test_baselines_warm_up_over_their_window():
    d = oodwatch.Detector("zscore", pre=F, threshold=3.0, window=20)
    assert d.warm_up == 20 and d.kind == "zscore"
