import pytest

import oodwatch


def test_gaussian_is_validated_with_the_library_message():
    with pytest.raises(ValueError, match="standard deviation must be finite"):
        oodwatch.Gaussian(0.0, -1.0)
    with pytest.raises(ValueError):
        oodwatch.Gaussian(float("nan"), 1.0)
    g = oodwatch.Gaussian(1.5, 0.5)
    assert (g.mean, g.sd) == (1.5, 0.5)


def test_mixture_weights_must_sum_to_one():
    with pytest.raises(ValueError, match="weight"):
        oodwatch.Mixture([(0.5, 0.0, 1.0), (0.2, 1.0, 1.0)])
    m = oodwatch.Mixture([(0.6, 1.0, 0.3), (0.4, 2.0, 0.5)])
    assert m.k == 2
    assert m.components == [(0.6, 1.0, 0.3), (0.4, 2.0, 0.5)]
    assert m.mean == pytest.approx(1.4)
    assert m.bic_table is None


def test_the_command_line_spelling_round_trips():
    m = oodwatch.Mixture([(0.6, 1.0, 0.3), (0.4, 2.0, 0.5)])
    again = oodwatch.Mixture.parse(m.spec)
    flat = [v for c in m.components for v in c]
    assert [v for c in again.components for v in c] == pytest.approx(flat)
    assert oodwatch.Mixture.parse("normal:0,1").components == [(1.0, 0.0, 1.0)]
    with pytest.raises(ValueError):
        oodwatch.Mixture.parse("normal:0")


def test_models_must_be_models():
    with pytest.raises(TypeError, match="pre must be a Gaussian or a Mixture"):
        oodwatch.Detector("mix", pre=[1.0], post=oodwatch.Gaussian(0, 1), threshold=1.0)
