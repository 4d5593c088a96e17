"""IPPO (de Witt et al. 2020): each agent maximises its own persona reward with a local critic."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from sfdpo_sumo.algos.batch import RolloutBatch
from sfdpo_sumo.algos.ppo import Algorithm, CriticTarget, PPOConfig
from sfdpo_sumo.algos.ppo_losses import gae


@dataclass
class IPPOConfig(PPOConfig):
    """IPPO uses the shared PPO fields only."""


class IPPO(Algorithm):
    name = "ippo"
    config_class = IPPOConfig
    config: IPPOConfig

    def build(self) -> None:
        self.policy = self.make_policy()
        self.critic = self.make_critic()

    def learner_modules(self) -> dict[str, nn.Module]:
        return {"critic": self.critic}

    def update(self, batch: RolloutBatch) -> dict[str, float]:
        cfg = self.config
        b = self.check_batch(batch)
        x = self.policy_input(b.obs, b.context)

        # The env's own reward: the persona's weighted sum of features (paper eq. 1 with fixed w).
        reward = (b.persona_w * b.features).sum(dim=-1)
        with torch.no_grad():
            values = self.critic(x)
            advantages, returns = gae(reward, values, b.done, cfg.gamma, cfg.gae_lambda)

        critics = [CriticTarget(self.critic, x, values, returns)]
        stats = self.ppo_epochs(x, b.actions, b.logp, self.prepare_advantages(advantages), critics)
        stats["approx_kl"] = self.policy_kl(x, b.actions, b.logp)
        stats["reward_mean"] = reward.mean().item()
        return stats
