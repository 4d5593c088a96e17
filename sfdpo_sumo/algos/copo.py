"""CoPO (Peng et al. 2021): local coordination by an LCF angle, global coordination by a meta-gradient.

Local: each agent draws an LCF angle phi per episode, sees it in its input, and is trained on the
coordinated advantage cos(phi) A_ind + sin(phi) A_nei. Global: after the PPO update, the LCF
distribution moves so that the PPO update it induces raises the global (mean over agents) return.
Reference: decisionforce/CoPO, copo_code/copo/torch_copo/algo_copo.py (meta_update) and
utils/env_wrappers.py (LCFEnv: neighbourhood/global rewards, LCF sampling).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor, nn
from torch.func import functional_call, jvp

from sfdpo_sumo.algos.batch import RolloutBatch, gather_mean, step_mean
from sfdpo_sumo.algos.models import log_prob
from sfdpo_sumo.algos.ppo import Algorithm, CriticTarget, PPOConfig
from sfdpo_sumo.algos.ppo_losses import clipped_surrogate, gae, minibatch_indices, normalize

HALF_PI = math.pi / 2


@dataclass
class CoPOConfig(PPOConfig):
    # 10x CoPO's 1e-4: Adam moves the LCF by about lr per step whatever the gradient, so at 1e-4 our
    # 75-iteration runs could move it a few degrees at most (3.1 degrees measured with a consistent
    # sign, Table 1 v2 copo seed 0); CoPO trains for millions of steps. At 5e-4 (Table 1 v4) it moved
    # +8.2, +5.0 and +4.9 degrees over the three seeds (experiments/README.md).
    lcf_lr: float = 1e-3
    lcf_iters: int = 5  # passes over the batch for the LCF meta update (their lcf_num_iters)
    initial_lcf_std: float = 0.1  # in units of pi/2, i.e. 9 degrees (their initial_lcf_std)
    # Their global advantage uses gamma = 1 (compute_global_advantage); kept for fidelity.
    global_gamma: float = 1.0
    # Neighbourhood reward of an agent with nobody within 40 m. "zero" is what their LCFEnv does
    # ("do not provide neighbour rewards if no neighbour"); "self" uses the agent's own reward,
    # which keeps cos+sin mixing from rescaling a lone agent's reward. Default: fidelity to CoPO.
    no_neighbour_reward: str = "zero"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.no_neighbour_reward not in ("zero", "self"):
            raise ValueError(
                f"CoPOConfig.no_neighbour_reward must be 'zero' or 'self', got {self.no_neighbour_reward!r}"
            )
        if self.lcf_lr <= 0 or self.lcf_iters < 0 or self.initial_lcf_std <= 0 or not 0 < self.global_gamma <= 1:
            raise ValueError(
                "CoPOConfig: lcf_lr and initial_lcf_std must be > 0, lcf_iters >= 0, 0 < global_gamma <= 1"
            )


class LCFDistribution(nn.Module):
    """Normal over the LCF in units of pi/2: mean tanh(p0) in (-1, 1), std exp(p1)."""

    def __init__(self, initial_std: float) -> None:
        super().__init__()
        self.params = nn.Parameter(torch.tensor([0.0, math.log(initial_std)]))

    @property
    def mean(self) -> Tensor:
        return torch.tanh(self.params[0]).clamp(-1 + 1e-6, 1 - 1e-6)

    @property
    def std(self) -> Tensor:
        return torch.exp(self.params[1].clamp(-20.0, 2.0))

    def sample_angle(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """phi in radians for n new agents. Clipped to [-pi/2, pi/2] as their LCFEnv clips to [-1, 1]:
        beyond that range the agent would be weighting a negated reward."""
        with torch.no_grad():
            mean, std = self.mean.item(), self.std.item()
        lcf = np.clip(rng.normal(mean, std, size=n), -1.0, 1.0)
        return (lcf * HALF_PI).astype(np.float32)

    @torch.no_grad()
    def noise(self, phi: Tensor) -> Tensor:
        """The standard-normal draw behind each angle phi (radians) under the current parameters."""
        return (phi / HALF_PI - self.mean) / self.std

    def angle(self, noise: Tensor) -> Tensor:
        """Re-parameterised phi (radians) of standard-normal draws, differentiable in the parameters."""
        return (self.mean + self.std * noise) * HALF_PI


class CoPO(Algorithm):
    name = "copo"
    config_class = CoPOConfig
    config: CoPOConfig

    @property
    def context_dim(self) -> int:
        return 1  # phi, radians

    def policy_input(self, obs: Tensor, context: Tensor) -> Tensor:
        return torch.cat([obs, context / HALF_PI], dim=-1)  # LCF seen in [-1, 1]

    def build(self) -> None:
        self.policy = self.make_policy()
        # Three local critics on the policy input (obs + LCF), as their model without a
        # centralised critic: individual, neighbourhood and global returns.
        self.critic_ind = self.make_critic()
        self.critic_nei = self.make_critic()
        self.critic_global = self.make_critic()
        self.lcf = LCFDistribution(self.config.initial_lcf_std)

    def build_optimizers(self) -> None:
        self.optimizers["lcf"] = torch.optim.Adam(self.lcf.parameters(), lr=self.config.lcf_lr)

    def actor_modules(self) -> dict[str, nn.Module]:
        return {"policy": self.policy, "lcf": self.lcf}  # workers sample phi from the current LCF

    def learner_modules(self) -> dict[str, nn.Module]:
        return {"critic_ind": self.critic_ind, "critic_nei": self.critic_nei, "critic_global": self.critic_global}

    def sample_context(self, n_agents: int, rng: np.random.Generator) -> np.ndarray:
        return self.lcf.sample_angle(n_agents, rng)[:, None]

    def update(self, batch: RolloutBatch) -> dict[str, float]:
        cfg = self.config
        b = self.check_batch(batch)
        x = self.policy_input(b.obs, b.context)
        phi = b.context[:, 0]

        # Rewards: individual, neighbourhood (mean over others within 40 m), global (mean over all
        # agents at that env step).
        r_ind = (b.persona_w * b.features).sum(dim=-1)
        empty = torch.zeros_like(r_ind) if cfg.no_neighbour_reward == "zero" else r_ind
        r_nei = gather_mean(r_ind, b.neighbours, empty)
        r_global = step_mean(r_ind, b.step_id)

        with torch.no_grad():
            v_ind, v_nei, v_global = self.critic_ind(x), self.critic_nei(x), self.critic_global(x)
            adv_ind, ret_ind = gae(r_ind, v_ind, b.done, cfg.gamma, cfg.gae_lambda)
            adv_nei, ret_nei = gae(r_nei, v_nei, b.done, cfg.gamma, cfg.gae_lambda)
            adv_global, ret_global = gae(r_global, v_global, b.done, cfg.global_gamma, cfg.gae_lambda)

        # Local coordination: the PPO advantage is the LCF-weighted mix. Its raw std is kept to scale
        # the re-parameterised mix in the meta update as the PPO step scaled it.
        coordinated = torch.cos(phi) * adv_ind + torch.sin(phi) * adv_nei
        coord_std = coordinated.std().clamp(min=1e-4) if cfg.normalize_advantages else coordinated.new_ones(())

        # pi_old's parameters, for the meta-gradient (the policy has no buffers).
        old_params = {name: p.detach().clone() for name, p in self.policy.named_parameters()}
        critics = [
            CriticTarget(self.critic_ind, x, v_ind, ret_ind),
            CriticTarget(self.critic_nei, x, v_nei, ret_nei),
            CriticTarget(self.critic_global, x, v_global, ret_global),
        ]
        stats = self.ppo_epochs(x, b.actions, b.logp, self.prepare_advantages(coordinated), critics)
        stats["approx_kl"] = self.policy_kl(x, b.actions, b.logp)

        stats.update(
            self.meta_update(x, b.actions, b.logp, phi, adv_ind, adv_nei, normalize(adv_global), coord_std, old_params)
        )
        stats["reward_mean"] = r_ind.mean().item()
        stats["lcf_mean"] = self.lcf.mean.item() * 90.0
        stats["lcf_std"] = self.lcf.std.item() * 90.0
        return stats

    def meta_update(
        self,
        x: Tensor,
        actions: Tensor,
        logp_behaviour: Tensor,
        phi: Tensor,
        adv_ind: Tensor,
        adv_nei: Tensor,
        adv_global: Tensor,
        coord_std: Tensor,
        old_params: dict[str, Tensor],
    ) -> dict[str, float]:
        """Global coordination: the LCF's meta-gradient by the chain rule through the PPO step, per sample.

        To first order the PPO step is theta' = theta + alpha grad_theta E_i[ratio_i Ahat_i(phi_i)], Ahat the
        standardised coordinated advantage, and at theta_old grad ratio_i = grad log pi_old(a_i|s_i). So
            dJ_global(theta') / dphi_i = alpha / N * c_i * dAhat_i/dphi_i,
            c_i = grad_theta' J_global(theta') . grad_theta log pi_old(a_i|s_i).
        The product must be taken per sample: the batch mean of c times the mean of dAhat/dphi (the estimator
        this replaced) multiplies two means that are ~zero on-policy, so its sign was noise.

        c comes from one backward pass (g = grad J_global at the new policy on the whole batch; g does not depend
        on the LCF) and one forward-mode jvp of pi_old's per-row log-probs along g, with no per-sample gradient.
        The LCF enters through the batch's own phi, re-parameterised as phi_i = (mean + std eps_i) pi/2 with eps_i
        read off phi_i, since that phi is what the PPO step saw. Ahat = (A - m) / s as in the PPO step: the
        derivative of the batch mean m amounts to centring c (a baseline, zero on average); s is held fixed
        (the PPO step's Adam largely undoes the advantage's scale).
        """
        cfg = self.config
        c = self.global_alignment(x, actions, logp_behaviour, adv_global, old_params)
        c = c - c.mean()
        eps = self.lcf.noise(phi)
        free = phi.abs() < HALF_PI - 1e-4  # a draw clipped to +-pi/2 does not move with the LCF

        def lcf_loss(idx: Tensor) -> Tensor:
            phi_r = torch.where(free[idx], self.lcf.angle(eps[idx]), phi[idx])
            coordinated = torch.cos(phi_r) * adv_ind[idx] + torch.sin(phi_r) * adv_nei[idx]
            return -(c[idx] * coordinated).mean() / coord_std  # minimised: Adam ascends J_global

        with torch.no_grad():  # the estimate of dJ_global/dphi per row (up to alpha), for the log
            d_coord = -torch.sin(phi) * adv_ind + torch.cos(phi) * adv_nei
            grad_dot = (c * d_coord * free).mean() / coord_std
        totals = {"lcf_loss": 0.0, "lcf_meta_grad_norm": 0.0}
        n_steps = 0
        for _ in range(cfg.lcf_iters):
            for idx in minibatch_indices(len(actions), cfg.minibatch_size, self.generator):
                loss = lcf_loss(idx)
                self.optimizers["lcf"].zero_grad()
                loss.backward()
                grad = self.lcf.params.grad
                assert grad is not None  # backward() has just filled it
                totals["lcf_meta_grad_norm"] += grad.norm().item()
                self.optimizers["lcf"].step()
                totals["lcf_loss"] += loss.item()
                n_steps += 1
        return {"lcf_grad_dot": grad_dot.item(), **{k: v / max(n_steps, 1) for k, v in totals.items()}}

    def global_alignment(
        self, x: Tensor, actions: Tensor, logp_behaviour: Tensor, adv_global: Tensor, old_params: dict[str, Tensor]
    ) -> Tensor:
        """c_i = grad_theta' J_global(theta') . grad_theta log pi_old(a_i|s_i) for every row i, as one vector."""
        trained = {name: p for name, p in self.policy.named_parameters() if p.requires_grad}
        new_loss = clipped_surrogate(log_prob(self.policy(x), actions), logp_behaviour, adv_global, self.config.clip)
        grads = torch.autograd.grad(new_loss, list(trained.values()))
        # The ascent direction of J_global; zero along parameters the PPO step does not train.
        ascent = {name: -g for name, g in zip(trained, grads)}
        tangent = {name: ascent.get(name, torch.zeros_like(p)) for name, p in old_params.items()}

        def old_logp(params: dict[str, Tensor]) -> Tensor:
            return log_prob(functional_call(self.policy, params, (x,)), actions)

        return jvp(old_logp, (old_params,), (tangent,))[1]
