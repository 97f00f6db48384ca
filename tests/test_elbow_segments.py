"""The elbow model's segments: the paper split, the de Leva presets and validation."""

import dataclasses
import math

import pytest

from fallenv.physics.elbow.segments import (
    DE_LEVA_MASS,
    ChainParameters,
    Segment,
    de_leva_segments,
)
from fallenv.physics.paper.parameters import BodyParameters


def test_paper_preset_is_table_1_split_at_the_elbow():
    p, b = ChainParameters.paper(), BodyParameters()
    assert p == ChainParameters()
    assert (p.m1, p.a1, p.l1, p.I1, p.c1, p.c2, p.g) == (b.m1, b.a1, b.l1, b.I1, b.c1, b.c2, b.g)
    arm = p.straight_arm()
    for got, want in ((arm.m, b.m2), (arm.l, b.l2), (arm.a, b.a2), (arm.I, b.I2)):
        assert math.isclose(got, want, rel_tol=1e-13)
    # de Leva's male mass and length ratios (0.0271 : 0.0223, 0.2817 : 0.2689 m).
    assert p.m2 / p.m3 == pytest.approx(0.0271 / 0.0223, rel=1e-12)
    assert p.l2 / p.l3 == pytest.approx(0.2817 / 0.2689, rel=1e-12)
    assert 0 < p.a2 < p.l2 and 0 < p.a3 < p.l3


def test_paper_split_of_another_body():
    body = BodyParameters(m2=8.0, a2=0.25, l2=0.6, I2=0.3)
    arm = ChainParameters.paper(body).straight_arm()
    assert (arm.m, arm.a, arm.l, arm.I) == pytest.approx((8.0, 0.25, 0.6, 0.3), rel=1e-12)
    with pytest.raises(ValueError, match="I2 must exceed"):
        ChainParameters.paper(BodyParameters(I2=0.01))


@pytest.mark.parametrize("sex", ["male", "female"])
def test_de_leva_presets_scale_with_mass_and_height(sex):
    ref = ChainParameters.de_leva(sex)
    scaled = ChainParameters.de_leva(sex, height=2 * {"male": 1.741, "female": 1.735}[sex],
                                     mass=3 * DE_LEVA_MASS[sex])  # fmt: skip
    for i in (1, 2, 3):
        s, r = scaled.segment(i), ref.segment(i)
        assert s.m == pytest.approx(3 * r.m, rel=1e-12)
        assert s.l == pytest.approx(2 * r.l, rel=1e-12)
        assert s.a == pytest.approx(2 * r.a, rel=1e-12)
        assert math.isclose(s.I, 12 * r.I, rel_tol=1e-12)
    # Both arms are 2 x (upper arm + forearm + hand) of de Leva's mass fractions.
    per_arm = {"male": 0.0271 + 0.0162 + 0.0061, "female": 0.0255 + 0.0138 + 0.0056}[sex]
    assert ref.m2 + ref.m3 == pytest.approx(2 * per_arm * DE_LEVA_MASS[sex], rel=1e-12)


def test_de_leva_forearm_and_hand_agree_with_dempster_winter():
    # Dempster/Winter's "forearm and hand": centre of mass at 0.682 of the forearm length.
    fore = ChainParameters.de_leva("male")
    assert fore.a3 / fore.l3 == pytest.approx(0.682, rel=0.02)


def test_de_leva_body_1_at_the_papers_size_is_close_to_table_1():
    # At 68.4 kg and the stature where de Leva's shoulder-to-wrist is Table 1's l2 = 0.53 m.
    height = 0.53 / (0.2817 + 0.2689) * 1.741
    body1, _, _ = de_leva_segments("male", height, 68.4)
    b = BodyParameters()
    assert body1.m == pytest.approx(b.m1, rel=0.02)
    assert body1.l == pytest.approx(b.l1, rel=0.05)
    assert body1.a == pytest.approx(b.a1, rel=0.10)
    assert math.isclose(body1.I, b.I1, rel_tol=0.02)


FIELDS = [f.name for f in dataclasses.fields(ChainParameters)]


@pytest.mark.parametrize("name", FIELDS)
@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, "1.0", True])
def test_every_field_is_validated(name, bad):
    with pytest.raises(ValueError, match=name):
        ChainParameters(**{name: bad})


@pytest.mark.parametrize(
    "kwargs, match",
    [({"a1": 1.5}, "a1"), ({"a2": 0.3}, "a2"), ({"a3": 0.6}, "a3"), ({"m2": 0.0}, "m2")],
)
def test_centres_of_mass_must_lie_on_their_segments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ChainParameters(**kwargs)


def test_preset_arguments_are_validated():
    with pytest.raises(ValueError, match="sex"):
        ChainParameters.de_leva("other")
    with pytest.raises(ValueError, match="height"):
        ChainParameters.de_leva("male", height=-1.0)
    with pytest.raises(ValueError, match="mass"):
        ChainParameters.de_leva("male", mass=0.0)
    with pytest.raises(ValueError, match="m"):
        Segment(m=-1.0, l=1.0, a=0.5, I=0.1)
