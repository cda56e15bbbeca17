"""CSE169 .skin reader: counts, weights, binding matrix convention, skinning at the bind
pose, and line-numbered errors."""
from __future__ import annotations

import random

import numpy as np
import pytest

import graphrt
from conftest import shared_file
from graphrt.diagnostics import FormatError
from graphrt.formats.skin import parse_skin

SKINS = {  # file: (vertices, triangles, bindings, skeleton)
    "anim/wasp.skin": (694, 1236, 23, "anim/wasp.skel"),
    "anim/wasp2.skin": (694, 1236, 23, "anim/wasp2.skel"),
    "anim/tube.skin": (240, 456, 2, "anim/tube.skel"),
}


def _lbs(world: np.ndarray, skin) -> np.ndarray:
    """Linear blend skinning written out in the test: Σ_k w_k · W_j · B_j⁻¹ · v."""
    inv = np.linalg.inv(skin.bind_matrices)
    v = np.concatenate([skin.positions, np.ones((len(skin.positions), 1))], axis=1)
    out = np.zeros((len(v), 4))
    for k in range(skin.joints.shape[1]):
        m = world[skin.joints[:, k]] @ inv[skin.joints[:, k]]            # (V, 4, 4)
        out += skin.weights[:, k, None] * np.einsum("vij,vj->vi", m, v)
    return out[:, :3]


@pytest.mark.parametrize("name", SKINS)
def test_counts_and_weights(name):
    vertices, triangles, bindings, _ = SKINS[name]
    skin = graphrt.load_skin(shared_file(name))
    assert skin.positions.shape == (vertices, 3) and skin.normals.shape == (vertices, 3)
    assert skin.triangles.shape == (triangles, 3) and skin.bind_matrices.shape == (bindings, 4, 4)
    assert skin.joints.shape == skin.weights.shape and skin.joints.shape[0] == vertices
    np.testing.assert_allclose(skin.weights.sum(axis=1), 1.0, rtol=0, atol=1e-15)
    assert skin.joints.max() < bindings and skin.triangles.max() < vertices
    np.testing.assert_allclose(np.linalg.norm(skin.normals, axis=1), 1.0, atol=2e-4)
    np.testing.assert_array_equal(skin.bind_matrices[:, 3], np.tile([0, 0, 0, 1.0], (bindings, 1)))


def test_weights_are_the_file_weights_normalised():
    text = open(shared_file("anim/wasp2.skin")).read()
    rows = text[text.index("skinweights"):text.index("triangles")].splitlines()[1:-1]
    skin = graphrt.load_skin(shared_file("anim/wasp2.skin"))
    for v, row in enumerate(rows):
        numbers = row.split()
        pairs = [(int(numbers[1 + 2 * i]), float(numbers[2 + 2 * i])) for i in range(int(numbers[0]))]
        total = sum(w for _, w in pairs)
        assert abs(total - 1.0) < 2e-6                       # the file's rounding
        for k, (j, w) in enumerate(pairs):
            assert skin.joints[v, k] == j and skin.weights[v, k] == pytest.approx(w / total, abs=1e-15)


def test_first_rows_as_in_the_file():
    skin = graphrt.load_skin(shared_file("anim/wasp.skin"))
    np.testing.assert_array_equal(skin.positions[0], [0.12623, 0.73017, -0.92655])
    np.testing.assert_array_equal(skin.normals[0], [0.72109, -0.13469, -0.67962])
    np.testing.assert_array_equal(skin.triangles[0], [9, 8, 1])
    assert (skin.joints[0, 0], skin.weights[0, 0]) == (1, 1.0)
    # the 4th row of a binding is the joint's position: the translation column
    np.testing.assert_array_equal(skin.bind_matrices[0, :3, 3], [0.0, 0.95, -0.15])


@pytest.mark.parametrize("name", SKINS)
def test_world_equal_to_bind_gives_the_file_positions(name):
    skin = graphrt.load_skin(shared_file(name))
    world = skin.bind_matrices
    np.testing.assert_allclose(_lbs(world, skin), skin.positions, rtol=0, atol=1e-14)
    from graphrt.skinning import skin_vertices
    np.testing.assert_allclose(skin_vertices(world[None], skin)[0], skin.positions, rtol=0, atol=1e-14)


@pytest.mark.parametrize("name", SKINS)
def test_bindings_are_the_skeleton_at_its_bind_pose(name):
    """The d rows are the joints' FK positions with every angle 0 and the root where the
    root binding puts it: the rows are the columns of the world matrix."""
    skin = graphrt.load_skin(shared_file(name))
    rig = graphrt.load_rig(shared_file(SKINS[name][3]))
    pose = rig.rest_pose()
    pose.floats[0, 3:] = 0.0
    pose.floats[0, :3] = skin.bind_matrices[0, :3, 3]
    world = rig.forward_kinematics(pose)[0]
    np.testing.assert_allclose(world, skin.bind_matrices, atol=1e-9)


def test_posed_skin_moves_with_its_joint():
    skin = graphrt.load_skin(shared_file("anim/tube.skin"))
    rig = graphrt.load_rig(shared_file("anim/tube.skel"))
    pose = rig.rest_pose()
    pose.floats[0, 3:] = 0.0
    pose.floats[0, :3] = skin.bind_matrices[0, :3, 3]
    pose.floats[0, 8] = 0.5                                  # bend the elbow about z
    world = rig.forward_kinematics(pose)[0]
    expect = _lbs(world, skin)
    np.testing.assert_allclose(rig.skin(pose, skin)[0], expect, atol=1e-9)
    only_elbow = (skin.joints == 1).any(axis=1) & (skin.weights.max(axis=1) == 1.0) & (skin.joints[:, 0] == 1)
    assert np.abs(expect[only_elbow] - skin.positions[only_elbow]).max() > 0.1


# -- errors ------------------------------------------------------------------------------
GOOD = """positions 3 {
  0 0 0
  1 0 0
  0 1 0
}
skinweights 3 {
  1 0 1
  2 0 0.5 1 0.5
  1 1 1
}
triangles 1 {
  0 1 2
}
bindings 2 {
  matrix {
    1 0 0
    0 1 0
    0 0 1
    0 0 0
  }
  matrix {
    0 1 0
    -1 0 0
    0 0 1
    1 2 3
  }
}
"""


def test_good_synthetic_and_matrix_columns():
    skin = parse_skin(GOOD, "good.skin")
    b = skin.bind_matrices[1]
    np.testing.assert_array_equal(b[:3, 0], [0, 1, 0])       # row a = x axis = column 0
    np.testing.assert_array_equal(b[:3, 1], [-1, 0, 0])
    np.testing.assert_array_equal(b[:3, 3], [1, 2, 3])
    np.testing.assert_array_equal(skin.weights, [[1, 0], [0.5, 0.5], [1, 0]])
    np.testing.assert_allclose(skin.normals, np.tile([0, 0, 1.0], (3, 1)))   # computed: none given


def _error(text: str):
    with pytest.raises(FormatError) as err:
        parse_skin(text, "bad.skin")
    return err.value.errors[0]


@pytest.mark.parametrize("text, code, line, col", [
    (GOOD.replace("positions 3", "positions 4"), "skin-count", 5, 1),
    (GOOD.replace("positions 3", "positions 2"), "skin-count", 4, 3),
    (GOOD.replace("skinweights 3", "skinweights 2"), "skin-count", 9, 3),
    (GOOD.replace("  0 1 2\n", "  0 1 7\n"), "skin-index", 11, 1),
    (GOOD.replace("  1 1 1\n", "  1 5 1\n"), "skin-index", 6, 1),
    (GOOD.replace("0 0 0\n  1 0 0", "0 0 0\n  1 x 0"), "skin-number", 3, 5),
    (GOOD.replace("  1 0 1\n", "  1 0 -1\n"), "skin-weight", 7, 7),
    (GOOD.replace("  1 0 1\n", "  0\n"), "skin-weight", 7, 3),
    (GOOD.replace("bindings 2", "bindings 3"), "skin-count", 27, 1),
    (GOOD.replace("    1 2 3\n", ""), "skin-count", 25, 3),
    (GOOD.replace("triangles 1 {\n  0 1 2\n}\n", ""), "skin-missing", 1, 1),
    (GOOD + "positions 0 { }\n", "skin-duplicate", 28, 1),
    (GOOD + "vertices 0 { }\n", "skin-syntax", 28, 1),
    (GOOD[:-3], "skin-truncated", 26, 4),
    (GOOD.replace("positions 3", "positions 3000000000000"), "skin-count", 5, 1),
    ("", "skin-missing", 1, 1),
])
def test_bad_skin_files(text, code, line, col):
    d = _error(text)
    assert (d.code, d.line, d.column) == (code, line, col), d.format()


@pytest.mark.parametrize("name", SKINS)
def test_truncated_real_skins_are_format_errors(name):
    text = open(shared_file(name), newline="").read()
    end = text.rindex("}")
    rng = random.Random(name)
    for cut in sorted(rng.sample(range(end), 25)) + [end]:
        with pytest.raises(FormatError) as err:
            parse_skin(text[:cut], name)
        assert err.value.errors[0].code.startswith("skin-")
