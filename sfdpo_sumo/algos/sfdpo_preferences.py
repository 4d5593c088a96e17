"""SFDPO's preference model Omega and the rewards and advantages built from the weights it draws
(algos/sfdpo.py)."""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn
from torch.distributions import Normal

from sfdpo_sumo.algos.batch import gather_mean, members_with_self
from sfdpo_sumo.algos.models import mlp

# A crash puts -COLLISION_PENALTY = -5 in the safety feature of the trip's last row
# (sfdpo_sumo/env/features.py, terminal_features); a row that drives on carries at most the small
# TTC cost (-TTC_RATE * dt). Half the penalty tells them apart without the learners importing the env.
COLLISION_SAFETY = -2.5
# Bounds on Omega's log-std (in logit units): below 0.05 a subjective weight barely varies between
# episodes and the preference surrogate goes blind; above 2 the sigmoid saturates most draws.
OMEGA_LOG_STD_BOUNDS = (math.log(0.05), math.log(2.0))


class PreferenceModel(nn.Module):
    """Omega: a diagonal Gaussian over the logits z of the learned weights, given the persona.

    Learned are the subjective weights, and the objective ones too when objective_range > 0.
    `squash(z)` gives what the policy sees: sigmoid levels in (0, 1) for subjective weights, tanh
    modulations in (-1, 1) for objective ones; `weights(z, persona_w)` the reward weights in the
    env's units, anchored on the exact persona weights of the batch.

    Omega's input is the persona alone, not the whole observation: a draw lasts the episode
    (sfdpo_sumo/train/rollout.py draws an agent's context once, when it appears), so its
    distribution can depend only on what is fixed for the episode. The paper's w_{i,t} may change
    over time; a draw per step would need the rollout to redraw contexts every step, and a mean
    that follows the observation under noise fixed per episode has no likelihood to train on.
    """

    def __init__(
        self,
        feature_dim: int,
        n_objective: int,
        hidden_sizes: tuple[int, ...],
        objective_range: float,
        subjective_max: float,
        init_std: float,
    ) -> None:
        super().__init__()
        self.n_objective = n_objective
        self.n_learned_objective = n_objective if objective_range > 0 else 0
        self.objective_range = objective_range
        self.subjective_max = subjective_max
        dim = feature_dim - n_objective + self.n_learned_objective
        # Small last layer: Omega starts at z ~ 0, i.e. objective weights = persona, subjective
        # weights at mid-range (neither selfish nor self-effacing before learning).
        self.net = mlp(feature_dim, hidden_sizes, dim, out_gain=0.01)
        # State-independent, like the base policy's: how widely to try weights is one choice per weight.
        self.log_std = nn.Parameter(torch.full((dim,), math.log(init_std)))

    def mean(self, persona: Tensor) -> Tensor:
        return self.net(persona)

    def std(self) -> Tensor:
        return self.log_std.clamp(*OMEGA_LOG_STD_BOUNDS).exp()

    def sample(self, persona: Tensor, noise: Tensor) -> Tensor:
        """z = mean + std * noise: the draw itself, and its re-parameterisation (differentiable)."""
        return self.mean(persona) + self.std() * noise

    def log_prob(self, persona: Tensor, z: Tensor) -> Tensor:
        return Normal(self.mean(persona), self.std()).log_prob(z).sum(dim=-1)

    def squash(self, z: Tensor) -> Tensor:
        k = self.n_learned_objective
        if not k:  # the default: subjective weights only (the same values as the concatenation below)
            return torch.sigmoid(z)
        return torch.cat([torch.tanh(z[:, :k]), torch.sigmoid(z[:, k:])], dim=-1)

    def weights(self, z: Tensor, persona_w: Tensor) -> Tensor:
        u = self.squash(z)
        m, k = self.n_objective, self.n_learned_objective
        objective = persona_w[:, :m] * (1.0 + self.objective_range * u[:, :k]) if k else persona_w[:, :m]
        return torch.cat([objective, self.subjective_max * u[:, k:]], dim=-1)


def personalised_advantage(w: Tensor, adv_b: Tensor) -> Tensor:
    """A^P = w . A^B: linear in w, so the gradient of anything built on A^P reaches Omega."""
    return (w * adv_b).sum(dim=-1)


def collided(features: Tensor, done: Tensor, safety: int) -> Tensor:
    """[N] bool: the rows on which a trip ended in a crash.

    A crash ends the trip, so it sits on a terminal row, whose safety feature is then -5 (see
    COLLISION_SAFETY). Both vehicles of a crash leave the traffic and both, if AVs, have such a row.
    """
    return (done > 0.5) & (features[:, safety] <= COLLISION_SAFETY)


def crash_cost(w: Tensor, features: Tensor, done: Tensor, safety: int) -> Tensor:
    """The part of each row's personalised reward that is a crash's cost (0 on every other row)."""
    return torch.where(collided(features, done, safety), w[:, safety] * features[:, safety], torch.zeros_like(done))


def socialised_reward(
    w: Tensor, features: Tensor, free_flow: Tensor, group: Tensor, kept: Tensor | None = None
) -> Tensor:
    """Loss sharing: r^S_i = ideal_i - mean_{j in group(i)} (ideal_j - r^P_j) (+ kept_i, see below).

    ideal = w . free_flow (what the agent would get alone at the speed limit), r^P = w . B. Each
    agent keeps its own ideal and carries an equal share of the group's total shortfall, so an agent
    that gains at the others' expense gains only 1/|group| of it. A lone agent gets r^S = r^P.
    kept [N] (a part of r^P, e.g. `crash_cost`) is taken out of the shared shortfall and stays whole
    with its own row: whoever crashed pays for the crash, the others of its group pay nothing of it.
    Linear in w, so differentiable in Omega's weights.
    """
    ideal = (w * free_flow).sum(dim=-1)
    shortfall = ideal - (w * features).sum(dim=-1)
    if kept is not None:
        shortfall = shortfall + kept  # kept is a cost (<= 0): the shortfall without it
    members, _ = members_with_self(group)
    shared = ideal - gather_mean(shortfall, members, shortfall)
    return shared if kept is None else shared + kept


def group_min(values: Tensor, group: Tensor) -> Tensor:
    """min over j in group(i) of values_j, the row itself included."""
    members, valid = members_with_self(group)
    return values[members.clamp(min=0)].masked_fill(~valid, float("inf")).min(dim=1).values


def preference_advantage(returns: Tensor, values: Tensor, group: Tensor) -> Tensor:
    """A^prefer_i = min_{j in group(i)} G_j - min_{j in group(i)} V_j: the worst-off member's advantage.

    G are the members' lambda-returns and V their values, in the same units. The min is taken over
    outcomes, then the baseline subtracted: a max-min (fair compromise, paper 2.3) of what the
    members get. The min over members' advantages G_j - V_j instead would compare gains, and for
    small changes in w its surrogate gradient is the members' mean slope: utilitarian, not fair.
    A lone agent gets its own advantage G_i - V_i.
    """
    return group_min(returns, group) - group_min(values, group)
