import numpy as np
import pytest
import torch

from pipeline.body_models import get_body_model
from pipeline.body_models.anny_body import SMPL_TO_SOMA, AnnyBody
from pipeline.body_models.base import smpl_global_rotations
from pipeline.body_models.smplx_body import PAPER_FOOT_VERTICES, MissingModelFile, SmplxBody
from pipeline.frames import to_z_up
from pipeline.motion import SmplParams
from pipeline.rotations import quat_to_matrix, rotvec_to_matrix
from pipeline.skeleton import JOINT_INDEX as J
from pipeline.skeleton import SMPL_JOINTS, SMPL_PARENTS

pytestmark = pytest.mark.slow


def params(frames, body_pose=None, orient=None, transl=None):
    return SmplParams(
        transl=np.zeros((frames, 3)) if transl is None else transl,
        global_orient=np.zeros((frames, 3)) if orient is None else orient,
        body_pose=np.zeros((frames, 21, 3)) if body_pose is None else body_pose,
        betas=None, gender="neutral", up_axis="y")


@pytest.fixture(scope="module")
def anny():
    return get_body_model("anny")


@pytest.fixture(scope="module")
def kick_params(motions_dir):
    k = np.load(motions_dir / "phuma_smplx" / "kick.npy").astype(np.float64)
    return params(len(k), k[:, 6:69].reshape(-1, 21, 3), k[:, 3:6], k[:, 0:3])


def test_anny_rest_pose_is_the_canonical_t_pose(anny):
    rest = anny.pose(params(1))
    j = rest.joints[0]
    assert j[J["left_hip"], 1] > j[J["pelvis"], 1] > j[J["right_hip"], 1]  # left is +Y
    assert j[J["head"], 2] > j[J["neck"], 2] > j[J["pelvis"], 2]  # up is +Z
    arm = j[J["left_wrist"]] - j[J["left_shoulder"]]
    assert arm[1] > 0.4 and abs(arm[2]) < 0.05  # T-pose: arms horizontal, to the side
    toe = j[J["left_foot"]] - j[J["left_ankle"]]
    assert toe[0] > 0.08  # facing +X
    assert np.allclose(rest.global_rot[0], [1, 0, 0, 0], atol=1e-6)


def test_anny_takes_smpl_rotations_bone_by_bone(anny):
    pose = np.zeros((1, 21, 3))
    pose[0, J["left_knee"] - 1] = [np.pi / 2, 0, 0]  # SMPL knee flexion about +X
    bent = anny.pose(params(1, pose)).joints[0]
    shin = bent[J["left_ankle"]] - bent[J["left_knee"]]
    assert shin[0] < -0.3 and abs(shin[2]) < 0.05  # the shank points backwards (-X)


@pytest.fixture(scope="module")
def unusual_anny(anny):
    """An Anny body far from the default phenotypes (each 0 or 1 in turn) and those phenotypes,
    posed 3 frames at a time (so that a clip of 8 frames runs 3 batches)."""
    phenotypes = {label: float(i % 2) for i, label in enumerate(anny.phenotype_labels)}
    return AnnyBody(phenotypes, batch_frames=3), phenotypes


@pytest.fixture(scope="module")
def default_anny(anny):
    return anny, None


@pytest.mark.parametrize("body", ["default_anny", "unusual_anny"])
def test_anny_joints_and_foot_points_equal_annys_full_forward_pass(body, request, kick_params):
    """Posing on the pruned rig (the joints' bones, the feet's and their ancestors) with our
    88-vertex skinning gives Anny's full forward pass (all 78 bones, every vertex skinned by
    Anny) on the same joints and vertices: on kick frames with every joint turned further at
    random (the toes included, which the kick holds at rest), for the default body in one batch
    and for an unusual one in several."""
    body, phenotypes = request.getfixturevalue(body)
    rng = np.random.default_rng(7)
    sub = params(8, kick_params.body_pose[:144:18] + rng.normal(0.0, 0.4, (8, 21, 3)),
                 kick_params.global_orient[:144:18], kick_params.transl[:144:18])
    posed = body.pose(sub)
    model = body._model
    labels = list(model.bone_labels)
    delta = torch.eye(4).repeat(8, len(labels), 1, 1)  # the whole rig, identity but the SMPL joints
    for j, name in enumerate(SMPL_JOINTS):
        rotvec = sub.global_orient if j == 0 else sub.body_pose[:, j - 1]
        delta[:, labels.index(SMPL_TO_SOMA[name]), :3, :3] = torch.as_tensor(rotvec_to_matrix(rotvec))
    delta[:, labels.index(SMPL_TO_SOMA["pelvis"]), :3, 3] = torch.as_tensor(sub.transl)
    with torch.no_grad():
        full = model(pose_parameters=delta, phenotype_kwargs=phenotypes)
    vertices = to_z_up(full["vertices"].numpy()[:, body.foot_vertex_indices.reshape(-1)], "y")
    heads = full["bone_poses"][:, [labels.index(SMPL_TO_SOMA[n]) for n in SMPL_JOINTS], :3, 3].numpy()
    assert len(body._kept_reference) == 24  # the 22 joints' bones, Hips and Neck2 of Anny's 78
    assert np.abs(posed.foot_points - vertices.reshape(8, 4, 22, 3)).max() < 1e-5
    assert np.abs(posed.joints - to_z_up(heads, "y")).max() < 1e-5
    assert np.abs(posed.joints[1:] - posed.joints[:-1]).max() > 0.05  # the frames differ


def test_anny_foot_regions_are_the_lowest_heel_and_toe_vertices(anny):
    rest = anny.pose(params(1))
    feet, j = rest.foot_points[0], rest.joints[0]
    lowest = feet[..., 2].min()
    assert feet[..., 2].max() - lowest < 0.03
    for r, (side, part) in enumerate([("left", "heel"), ("left", "toe"), ("right", "heel"), ("right", "toe")]):
        ankle_x = j[J[f"{side}_ankle"], 0]
        if part == "heel":
            assert np.all(feet[r, :, 0] < ankle_x)
        else:
            assert np.all(feet[r, :, 0] > ankle_x + 0.08)
        assert np.sign(feet[r, :, 1].mean() - j[J["pelvis"], 1]) == (1 if side == "left" else -1)


def test_global_rotations_carry_the_bones(anny, kick_params):
    """Each bone (child - joint) is the rest bone turned by the joint's global rotation."""
    posed = anny.pose(kick_params)
    rest = anny.pose(params(1)).joints[0]
    g = quat_to_matrix(posed.global_rot)
    for child, parent in enumerate(SMPL_PARENTS):
        if parent < 0:
            continue
        bone = posed.joints[:, child] - posed.joints[:, parent]
        expected = np.einsum("tij,j->ti", g[:, parent], rest[child] - rest[parent])
        assert np.abs(bone - expected).max() < 2e-5, child


def test_missing_smplx_file_is_named(tmp_path):
    with pytest.raises(MissingModelFile, match="SMPLX_NEUTRAL.npz") as err:
        SmplxBody(tmp_path)
    assert str(tmp_path) in str(err.value) and "smpl-x.is.tue.mpg.de" in str(err.value)


def _tiny_smplx(path, rng):
    """A structurally valid SMPL-X file (10475 vertices, 55 joints) with a made-up body:
    joint k is vertex k, no shape or pose blend shapes, each vertex skinned to one joint."""
    v, joints = 10475, 55
    rest = np.zeros((joints, 3))
    offsets = {1: (0.09, -0.09, 0), 2: (-0.09, -0.09, 0), 3: (0, 0.11, 0), 4: (0, -0.4, 0),
               5: (0, -0.4, 0), 6: (0, 0.13, 0), 7: (0, -0.4, 0), 8: (0, -0.4, 0),
               9: (0, 0.06, 0), 10: (0, -0.05, 0.12), 11: (0, -0.05, 0.12), 12: (0, 0.2, 0),
               13: (0.07, 0.1, 0), 14: (-0.07, 0.1, 0), 15: (0, 0.1, 0), 16: (0.1, 0, 0),
               17: (-0.1, 0, 0), 18: (0.27, 0, 0), 19: (-0.27, 0, 0), 20: (0.25, 0, 0),
               21: (-0.25, 0, 0)}
    parents = list(SMPL_PARENTS) + [15, 15, 15] + [20] * 15 + [21] * 15
    for k in range(1, 22):
        rest[k] = rest[parents[k]] + offsets[k]
    for k in range(22, joints):
        rest[k] = rest[parents[k]]
    template = rng.normal(scale=0.2, size=(v, 3))
    template[:joints] = rest
    weights = np.zeros((v, joints))
    weights[np.arange(v), rng.integers(0, 22, v)] = 1.0
    weights[np.arange(joints), np.arange(joints)] = 1.0
    feet = np.array(PAPER_FOOT_VERTICES)  # [LH, LT, RH, RT] on the ankles / feet
    for region, joint in zip(feet, (7, 10, 8, 11)):
        weights[region] = 0.0
        weights[region, joint] = 1.0
        template[region] = rest[joint] + rng.normal(scale=0.03, size=(22, 3))
    regressor = np.zeros((joints, v))
    regressor[np.arange(joints), np.arange(joints)] = 1.0
    np.savez_compressed(
        path, v_template=template, f=np.array([[0, 1, 2], [2, 3, 4]]), weights=weights,
        J_regressor=regressor, kintree_table=np.array([[-1] + parents[1:], list(range(joints))]),
        shapedirs=np.zeros((v, 3, 20)), posedirs=np.zeros((v, 3, 486), np.float32),
        hands_componentsl=np.eye(45), hands_componentsr=np.eye(45), hands_meanl=np.zeros(45),
        hands_meanr=np.zeros(45), lmk_faces_idx=np.zeros(51, np.int64),
        lmk_bary_coords=np.full((51, 3), 1 / 3))
    return template, rest


def test_smplx_path_with_a_test_built_model(tmp_path, kick_params):
    template, rest = _tiny_smplx(tmp_path / "SMPLX_NEUTRAL.npz", np.random.default_rng(0))
    body = SmplxBody(tmp_path)
    posed = body.pose(kick_params)
    # independent rigid forward kinematics of the same skeleton, then Y-up -> Z-up
    g = smpl_global_rotations(kick_params.global_orient, kick_params.body_pose)
    joints = np.empty((len(g), 22, 3))
    joints[:, 0] = rest[0] + kick_params.transl
    for k in range(1, 22):
        p = SMPL_PARENTS[k]
        joints[:, k] = joints[:, p] + np.einsum("tij,j->ti", g[:, p], rest[k] - rest[p])
    assert np.abs(posed.joints - to_z_up(joints, "y")).max() < 1e-4
    region = np.array(PAPER_FOOT_VERTICES)[1]  # left toe, skinned to the left foot joint
    feet = joints[:, None, 10] + np.einsum("tij,kj->tki", g[:, 10], template[region] - rest[10])
    assert np.abs(posed.foot_points[:, 1] - to_z_up(feet, "y")).max() < 1e-4
    # each joint's global rotation turns its rest bones (canonical Z-up T-pose facing +X) into
    # the posed bones: checked against the joints the model's forward pass produced
    rotations = quat_to_matrix(posed.global_rot.astype(np.float64))
    rest_z = to_z_up(rest, "y")
    for child in range(1, 22):
        parent = SMPL_PARENTS[child]
        turned = np.einsum("tij,j->ti", rotations[:, parent], rest_z[child] - rest_z[parent])
        assert np.abs(turned - (posed.joints[:, child] - posed.joints[:, parent])).max() < 1e-4, child


def test_one_model_per_definition(tmp_path):
    """A body model is built once for what defines it: Anny whatever gender, model folder or beta
    count a caller passes (it has none of them), SMPL-X once per folder, gender and beta count."""
    anny = get_body_model("anny")
    assert get_body_model("anny", str(tmp_path), "female", 16) is anny
    _tiny_smplx(tmp_path / "SMPLX_NEUTRAL.npz", np.random.default_rng(0))
    smplx = get_body_model("smplx", str(tmp_path))
    assert isinstance(smplx, SmplxBody) and get_body_model("smplx", str(tmp_path), "neutral", 10) is smplx
    fewer = get_body_model("smplx", str(tmp_path), "neutral", 8)
    assert fewer is not smplx and fewer._num_betas == 8 and smplx._num_betas == 10
    with pytest.raises(MissingModelFile, match="SMPLX_MALE.npz"):  # a gender is its own file
        get_body_model("smplx", str(tmp_path), "male")
    with pytest.raises(MissingModelFile, match="model_dir"):
        get_body_model("smplx")
    with pytest.raises(ValueError, match="unknown body model 'smpl'"):
        get_body_model("smpl")
