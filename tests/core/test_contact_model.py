"""core.contact_model: one owner of hard/soft, the block size and the offsets."""

import json

import numpy as np
import pytest

import graspforce as gf
from graspforce.core.contact_model import ContactModel, block_offsets, offsets, sizes
from graspforce.errors import InputError


def test_contact_model_is_its_public_string():
    soft = ContactModel("soft")
    assert soft is ContactModel.SOFT and soft == "soft" and f"{soft}" == "soft"
    assert json.dumps([ContactModel.HARD]) == '["hard"]'
    assert (ContactModel.HARD.size, ContactModel.SOFT.size) == (3, 4)
    assert ContactModel.SOFT.components == ("n", "t", "o", "m")
    assert (ContactModel.HARD.kind, ContactModel.SOFT.kind) == (0, 1)


def test_parse_refuses_other_models_naming_the_allowed_ones():
    with pytest.raises(InputError, match=r"friction model must be 'hard' or 'soft', got 'sf'"):
        ContactModel.parse("sf", "friction model")
    with pytest.raises(InputError, match="contact model must be 'hard' or 'soft'"):
        gf.Contact([0, 0, 0], [0, 0, 1], mu=0.5, model="elastic")


def test_sizes_and_offsets_follow_the_models():
    models = ["hard", "soft", "soft", "hard"]
    assert sizes(models).tolist() == [3, 4, 4, 3]
    assert offsets(models).tolist() == [0, 3, 7, 11, 14]
    assert block_offsets([]).tolist() == [0]


def test_contacts_and_problems_carry_the_model():
    hard = gf.Contact([0, -0.01, 0], [0, 1, 0], mu=0.6)
    soft = gf.Contact([0, 0.01, 0], [0, -1, 0], mu=0.6, model="soft", torsion=0.005)
    assert hard.model is ContactModel.HARD and soft.model is ContactModel.SOFT
    assert (hard.size, soft.size) == (3, 4)
    p = gf.ForceProblem(gf.Grasp([hard, soft]))
    assert p.models == ("hard", "soft") and all(isinstance(m, ContactModel) for m in p.models)
    assert p.offsets.tolist() == offsets(p.models).tolist() == [0, 3, 7]
    q = gf.ForceProblem.from_matrices(np.hstack([p.G[:, 3:], -p.G[:, 3:]]), "soft", 0.6, 0.005)
    assert q.models == (ContactModel.SOFT,) * 2 and q.sizes.tolist() == [4, 4]
    with pytest.raises(InputError, match="each model must be 'hard' or 'soft', got 'x'"):
        gf.ForceProblem.from_matrices(p.G, ["hard", "x"], 0.6, 0.005)
