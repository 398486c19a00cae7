import numpy as np

from pipeline.frames import Y_UP_TO_Z_UP, rotations_to_z_up, to_z_up
from pipeline.rotations import axis_rotation


def test_y_up_rest_frame_maps_onto_robot_frame():
    # SMPL rest pose: faces +Z, left +X, up +Y; robots: face +X, left +Y, up +Z.
    assert np.allclose(to_z_up(np.array([0, 0, 1.0]), "y"), [1, 0, 0])
    assert np.allclose(to_z_up(np.array([1.0, 0, 0]), "y"), [0, 1, 0])
    assert np.allclose(to_z_up(np.array([0, 1.0, 0]), "y"), [0, 0, 1])
    assert np.isclose(np.linalg.det(Y_UP_TO_Z_UP), 1.0)
    assert np.allclose(to_z_up(np.array([0.3, -0.2, 0.5]), "z"), [0.3, -0.2, 0.5])


def test_rotation_about_vertical_stays_about_vertical():
    yaw_y = axis_rotation("y", np.array(0.7))  # a turn in the Y-up frame
    assert np.allclose(rotations_to_z_up(yaw_y, "y"), axis_rotation("z", np.array(0.7)))
    p = np.array([0.2, 0.1, 0.4])
    assert np.allclose(to_z_up(yaw_y @ p, "y"), rotations_to_z_up(yaw_y, "y") @ to_z_up(p, "y"))
