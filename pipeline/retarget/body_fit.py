"""Body-model shape fit to a robot (SINK step 1; see :mod:`pipeline.retarget.shape`).

Anny: its ``default`` phenotypes (gender, age, muscle, weight, height, proportions), each in
[0, 1]; SMPL-X: 10 betas in [-5, 5]. The fit minimises the sum of squared differences between
the body's rest group lengths and the robot's, by L-BFGS-B with torch gradients.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from scipy.optimize import minimize

from pipeline.retarget.shape import GROUPS, RobotProportions
from pipeline.skeleton import JOINT_INDEX as J


def _fit(rest_joints: Callable[[Any], Any], start: np.ndarray, bounds: list[tuple[float, float]],
         robot: RobotProportions) -> tuple[np.ndarray, float]:
    import torch

    pairs = [(J[a], J[b]) for a, b in GROUPS.values()]
    target = torch.tensor([robot.lengths[g] for g in GROUPS], dtype=torch.float64)

    def loss(x: np.ndarray) -> tuple[float, np.ndarray]:
        params = torch.tensor(x, dtype=torch.float64, requires_grad=True)
        joints = rest_joints(params).to(torch.float64)
        lengths = torch.stack([torch.linalg.norm(joints[b] - joints[a]) for a, b in pairs])
        value = torch.sum((lengths - target) ** 2)
        value.backward()
        return value.item(), params.grad.numpy().astype(np.float64)

    result = minimize(loss, start, jac=True, method="L-BFGS-B", bounds=bounds,
                      options={"maxiter": 200})
    return result.x, float(np.sqrt(result.fun / len(pairs)))


def fit_anny(robot: RobotProportions) -> dict[str, Any]:
    """Anny phenotypes fitted to the robot's proportions, with the RMS length error (m)."""
    import torch

    from pipeline.body_models import get_body_model

    body = get_body_model("anny")
    labels = body.phenotype_labels
    body._model.to(torch.float64)
    try:
        x, rms = _fit(body.rest_joints, np.full(len(labels), 0.5), [(0.0, 1.0)] * len(labels), robot)
    finally:
        body._model.to(torch.float32)
    return {"body_model": "anny", "phenotypes": dict(zip(labels, map(float, x))), "rms_length_error_m": rms}


def fit_smplx(robot: RobotProportions, model_dir: str, gender: str = "neutral",
              num_betas: int = 10) -> dict[str, Any]:
    """SMPL-X betas fitted to the robot's proportions, with the RMS length error (m)."""
    import smplx
    import torch

    from pipeline.body_models.smplx_body import model_file

    model = smplx.SMPLX(model_path=str(model_file(model_dir, gender)), gender=gender,
                        num_betas=num_betas, use_pca=False, flat_hand_mean=True).double()

    def rest_joints(betas):
        return model(betas=betas[None]).joints[0, :22]

    x, rms = _fit(rest_joints, np.zeros(num_betas), [(-5.0, 5.0)] * num_betas, robot)
    return {"body_model": "smplx", "betas": [float(b) for b in x], "rms_length_error_m": rms}
