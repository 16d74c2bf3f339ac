from collections import Counter

import numpy as np
import pytest

from hexopt.errors import ConfigError
from hexopt.features import TemplateBank, patch_features, template_bank


def test_bank_sizes_and_families():
    """The 115 bank is 64 height/slope + 51 concavity templates; the 51 bank is its tail."""
    full, small = template_bank("115"), template_bank("51")
    assert len(full) == 115 and len(small) == 51
    assert full.templates.shape == (115, 11, 11)
    height_slope = {"slope", "step_up", "step_down"}
    assert sum(kind in height_slope for kind in full.kinds) == 64
    assert full.names[64:] == small.names
    assert np.array_equal(full.templates[64:], small.templates)
    counts = Counter(small.kinds)
    assert counts["flat"] == 1
    assert counts["bowl"] + counts["hole"] + counts["valley"] == 25
    assert counts["dome"] + counts["bump"] + counts["ridge"] == 25


@pytest.mark.parametrize("name", ["115", "51"])
def test_templates_are_relative_to_their_centre(name):
    """Every template's centre cell is 0 and names are unique."""
    bank = template_bank(name)
    assert np.all(bank.templates[:, 5, 5] == 0.0)
    assert len(set(bank.names)) == len(bank)


def test_convex_templates_mirror_concave_ones():
    """Each dome/bump/ridge is the negative of the bowl/hole/valley of the same parameters."""
    bank = template_bank("51")
    index = {name: i for i, name in enumerate(bank.names)}
    twins = {"bowl": "dome", "hole": "bump", "valley": "ridge"}
    pairs = 0
    for name, i in index.items():
        kind = name.split("_")[0]
        if kind in twins:
            j = index[name.replace(kind, twins[kind], 1)]
            assert np.array_equal(bank.templates[j], -bank.templates[i])
            pairs += 1
    assert pairs == 25


def test_slope_and_step_geometry():
    """Slopes rise g·0.01 m per cell towards their azimuth; steps change by H past 2.5 cells."""
    bank = template_bank("115")
    t = bank.templates[bank.names.index("slope_g0.6_az000")]
    assert t[5, 6] - t[5, 5] == pytest.approx(0.006)
    assert np.allclose(t[:, 0], t[0, 0])  # level across y
    up90 = bank.templates[bank.names.index("step_up_0.03_az090")]
    assert np.all(up90[8:] == 0.03) and np.all(up90[:8] == 0.0)  # rows are +y
    t180 = bank.templates[bank.names.index("slope_g0.6_az180")]
    assert np.allclose(t180, -t)


def test_concavity_shapes():
    """Bowls rise away from the centre, holes are level inside their radius, ridges along θ."""
    bank = template_bank("51")
    bowl = bank.templates[bank.names.index("bowl_R5_d0.02")]
    assert bowl[5, 10] == pytest.approx(0.02) and bowl[5, 7] == pytest.approx(0.02 * 0.16)
    hole = bank.templates[bank.names.index("hole_w1_d0.04")]
    assert hole[5, 6] == 0.0 and hole[6, 6] == 0.04
    ridge = bank.templates[bank.names.index("ridge_az000_w1_d0.02")]
    assert np.all(ridge[5] == 0.0) and np.all(ridge[4] == -0.02)


def test_features_are_informative_at_h50_not_at_h1():
    """At h=50 templates are told apart (median cross-feature < 0.5); at h=1 barely (> 0.9)."""
    bank = template_bank("115")
    x50 = patch_features(bank.templates, bank, 50.0)
    x1 = patch_features(bank.templates, bank, 1.0)
    assert np.allclose(np.diag(x50), 1.0)
    off = ~np.eye(len(bank), dtype=bool)
    assert np.median(x50[off]) < 0.5
    assert np.median(x1[off]) > 0.9


def test_bank_validation():
    """Mismatched shapes, duplicate names, unknown bank names and even sizes are ConfigErrors."""
    with pytest.raises(ConfigError):
        TemplateBank(np.zeros((2, 3, 3)), ("a",), ("flat",), 3)
    with pytest.raises(ConfigError):
        TemplateBank(np.zeros((2, 3, 3)), ("a", "a"), ("flat", "flat"), 3)
    with pytest.raises(ConfigError, match="unknown template bank"):
        template_bank("64")
    with pytest.raises(ConfigError):
        template_bank("115", size=10)


def test_other_patch_sizes():
    """Banks of other odd sizes keep the template count and zero centres."""
    bank = template_bank("115", size=7)
    assert bank.templates.shape == (115, 7, 7) and np.all(bank.templates[:, 3, 3] == 0)
    assert len(set(map(bytes, bank.templates.round(9)))) > 100


def test_signature_identifies_the_bank():
    """Banks of different name or size have different signatures."""
    sigs = {str(template_bank(n, s).signature()) for n in ("115", "51") for s in (9, 11)}
    assert len(sigs) == 4
