"""Policy networks for rsl-rl (``class_name: pipeline.learning.models:ReferenceResidualModel``).

The tracking teacher acts *around the reference*: its mean action is a network's output plus
the observation group ``reference_action``, the action that sets the joint targets to the
reference joint angles of the next control step (PD replay, see
:class:`~pipeline.learning.env.TrackingEnv`). With its last layer initialised near zero, an
untrained teacher is PD replay, and PPO learns the corrections that keep the robot balanced and
on track. That is what makes a few minutes of CPU training improve tracking measurably; the
environment's action space stays the same for every policy (targets around the default pose),
so a pelvis-only student, which must not see the reference joint angles, is distilled from the
teacher's actions directly.
"""

from __future__ import annotations

import torch
from rsl_rl.models import MLPModel
from rsl_rl.utils import unpad_trajectories
from tensordict import TensorDict

#: The observation group added to the network's output.
REFERENCE_ACTION = "reference_action"


class ReferenceResidualModel(MLPModel):
    """rsl-rl's ``MLPModel`` with ``obs["reference_action"]`` added to the network's mean output;
    the last linear layer's weights are scaled by ``output_gain`` and its bias zeroed at
    initialisation."""

    def __init__(self, obs: TensorDict, obs_groups: dict[str, list[str]], obs_set: str, output_dim: int,
                 output_gain: float = 0.01, **kwargs) -> None:
        super().__init__(obs, obs_groups, obs_set, output_dim, **kwargs)
        if REFERENCE_ACTION not in obs.keys():
            raise ValueError(f"ReferenceResidualModel needs the observation group {REFERENCE_ACTION!r}")
        self.output_dim = output_dim
        last = [m for m in self.mlp.modules() if isinstance(m, torch.nn.Linear)][-1]
        with torch.no_grad():
            last.weight[:output_dim].mul_(output_gain)
            last.bias[:output_dim].zero_()

    def forward(self, obs: TensorDict, masks: torch.Tensor | None = None, hidden_state=None,
                stochastic_output: bool = False) -> torch.Tensor:
        obs = unpad_trajectories(obs, masks) if masks is not None else obs
        out = self.mlp(self.get_latent(obs, masks, hidden_state))
        offset = obs[REFERENCE_ACTION]
        out = torch.cat([out[..., :self.output_dim] + offset, out[..., self.output_dim:]], dim=-1)
        if self.distribution is None:
            return out
        if stochastic_output:
            self.distribution.update(out)
            return self.distribution.sample()
        return self.distribution.deterministic_output(out)
