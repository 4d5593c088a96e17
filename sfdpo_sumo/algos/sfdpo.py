"""SFDPO: socially friendly driving policy optimisation (our concrete reading of the extended abstract).

Per iteration:
  1. prepare: preference weights w = Omega(obs, persona) -> per-feature GAE A^B from a successor
     feature critic -> personalised advantage A^P = w . A^B (eq. 1 through the critic); socialised
     reward by equal loss sharing in the interaction group -> socialised critic -> A^S.
  2. meta level: one differentiable inner step theta' = theta - alpha grad L^P(theta, Omega);
     Omega descends L^S(theta'(Omega)) - lambda_prefer E[A^prefer], A^prefer = min over the group of A^P.
  3. object level, sequential: PPO epochs on L^P (eq. 2), then PPO epochs on L^S (eq. 3).
Where the abstract is silent, the choice and its reason are written where it is made.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor, nn
from torch.func import functional_call

from sfdpo_sumo.algos.batch import RolloutBatch, gather_mean, members_with_self
from sfdpo_sumo.algos.networks import Critic, GaussianPolicy, log_prob, mlp
from sfdpo_sumo.algos.ppo import (ACTION_DIM, Algorithm, CriticTarget, PPOConfig, clipped_surrogate, gae,
                                  minibatch_indices, normalize)

# Feature order of the environment (DESIGN.md section 4): 4 objective, then 2 subjective.
DEFAULT_FEATURE_NAMES = ("progress", "comfort", "safety", "goal", "courtesy", "harmony")


@dataclass
class SFDPOConfig(PPOConfig):
    omega_hidden_sizes: tuple[int, ...] = (64, 64)  # "a small network"
    omega_lr: float = 3e-4
    # Objective weights = persona weight * (1 + objective_range * tanh(.)). Default 0: the objective
    # weights are the persona's own and Omega learns only the subjective ones, as the paper puts it
    # (2.3: "the main challenge ... is the acquisition of the weights of subjective driving
    # features"). Measured on the crossing with 0.5: the preference term (min over the group of
    # w . A^B) pushed the safety weight to its lower bound (5 -> 2.8 in 40 iterations), because
    # the worst-off agent's safety advantage is negative; lowering a weight "raised" its advantage.
    objective_range: float = 0.0
    # Subjective weights are what the socialised model must acquire (paper 2.3): learned freely in
    # [0, subjective_max]. Non-negative: courtesy and harmony are goods, never to be avoided.
    subjective_max: float = 1.0
    # alpha of the inner step. The meta-gradient is first-order in alpha and Omega's Adam rescales
    # it, so alpha mostly sets how far the look-ahead policy may move before clipping kicks in;
    # 0.1 keeps theta' inside the clip range for normalised advantages.
    inner_lr: float = 0.1
    # lambda_prefer of eq. 3, on A^prefer divided by the batch std of A^P so that it is unit-free.
    lambda_prefer: float = 0.1
    meta_epochs: int = 1  # passes over the batch in minibatches, one Omega step each
    # Ablations.
    # meta=False: no look-ahead; Omega only follows the preference term (with social) or is frozen
    #   at its initialisation (without social), i.e. w stays the persona plus mid-range subjective.
    meta: bool = True
    # social=False: no socialised reward, critic or L^S phase, no groups. The meta level's outer
    #   loss becomes the persona's own PPO loss (advantage persona_w . A^B): Omega then learns
    #   weights that make the policy better at the persona's true objective (an LIIR-style learned
    #   intrinsic reward, paper ref. [6]) instead of the group's socialised one.
    social: bool = True
    feature_names: tuple[str, ...] | None = None  # None: DEFAULT_FEATURE_NAMES when F == 6, else feature<i>

    def __post_init__(self) -> None:
        super().__post_init__()
        self.omega_hidden_sizes = tuple(int(h) for h in self.omega_hidden_sizes)
        if self.feature_names is not None:
            self.feature_names = tuple(str(n) for n in self.feature_names)
        checks = {
            "omega_hidden_sizes": len(self.omega_hidden_sizes) > 0 and all(h > 0 for h in self.omega_hidden_sizes),
            "omega_lr": self.omega_lr > 0,
            "objective_range": 0 <= self.objective_range <= 1,
            "subjective_max": self.subjective_max > 0,
            "inner_lr": self.inner_lr > 0,
            "lambda_prefer": self.lambda_prefer >= 0,
            "meta_epochs": self.meta_epochs >= 1,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"SFDPOConfig.{name} has an invalid value: {getattr(self, name)!r}")


class PreferenceModel(nn.Module):
    """Omega: from the observation (which ends with the persona) to bounded preference weights.

    forward() gives the normalised outputs u: tanh modulations in (-1, 1) for the objective
    features, sigmoid levels in (0, 1) for the subjective ones. weights() turns them into reward
    weights in the env's units, anchored on the exact persona weights of the batch.
    """

    def __init__(self, obs_dim: int, feature_dim: int, n_objective: int, hidden_sizes: tuple[int, ...],
                 objective_range: float, subjective_max: float) -> None:
        super().__init__()
        self.n_objective = n_objective
        self.objective_range = objective_range
        self.subjective_max = subjective_max
        # Small last layer: Omega starts at u ~ 0, i.e. objective weights = persona, subjective
        # weights at mid-range (neither selfish nor self-effacing before learning).
        self.net = mlp(obs_dim, hidden_sizes, feature_dim, out_gain=0.01)

    def forward(self, obs: Tensor) -> Tensor:
        h = self.net(obs)
        m = self.n_objective
        return torch.cat([torch.tanh(h[:, :m]), torch.sigmoid(h[:, m:])], dim=-1)

    def weights(self, obs: Tensor, persona_w: Tensor) -> Tensor:
        u = self(obs)
        m = self.n_objective
        objective = persona_w[:, :m] * (1.0 + self.objective_range * u[:, :m])
        subjective = self.subjective_max * u[:, m:]
        return torch.cat([objective, subjective], dim=-1)


def personalised_advantage(w: Tensor, adv_b: Tensor) -> Tensor:
    """A^P = w . A^B: linear in w, so the gradient of anything built on A^P reaches Omega."""
    return (w * adv_b).sum(dim=-1)


def socialised_reward(w: Tensor, features: Tensor, free_flow: Tensor, group: Tensor) -> Tensor:
    """Equal loss sharing: r^S_i = ideal_i - mean_{j in group(i)} (ideal_j - r^P_j).

    ideal = w . free_flow (what the agent would get alone at the speed limit), r^P = w . B. Each
    agent keeps its own ideal and carries an equal share of the group's total shortfall, so an agent
    that gains at the others' expense gains only 1/|group| of it. A lone agent gets r^S = r^P.
    """
    shortfall = (w * free_flow).sum(dim=-1) - (w * features).sum(dim=-1)
    members, _ = members_with_self(group)
    shared = gather_mean(shortfall, members, shortfall)
    return (w * free_flow).sum(dim=-1) - shared


def preference_advantage(a_p: Tensor, group: Tensor) -> Tensor:
    """A^prefer_i = min over j in group(i) of A^P_j (max-min fairness: raise the worst-off member)."""
    members, valid = members_with_self(group)
    values = a_p[members.clamp(min=0)].masked_fill(~valid, float("inf"))
    return values.min(dim=1).values


@dataclass
class Prepared:
    """Per-row quantities of one batch under the current Omega and critics (no gradient)."""

    x: Tensor  # policy input cat(obs, Omega's normalised outputs)
    w: Tensor  # [N, F] preference weights
    psi: Tensor  # [N, F] successor-feature predictions
    adv_b: Tensor  # [N, F] per-feature GAE
    ret_b: Tensor  # [N, F] per-feature returns
    a_p: Tensor  # [N] personalised advantage
    a_persona: Tensor  # [N] persona_w . A^B: the env reward's advantage (social=False outer loss)
    r_s: Tensor | None = None  # [N] socialised reward
    v_s: Tensor | None = None
    adv_s: Tensor | None = None
    ret_s: Tensor | None = None


class SFDPO(Algorithm):
    name = "sfdpo"
    config_class = SFDPOConfig
    config: SFDPOConfig

    @property
    def policy_input_dim(self) -> int:
        return self.obs_dim + self.feature_dim

    def policy_input(self, obs: Tensor, context: Tensor) -> Tensor:
        # The policy is conditioned on w (detached: Omega learns only through the rewards). It sees
        # Omega's normalised outputs rather than w in reward units: given the persona already in
        # obs that is the same information, it is well scaled whatever the reward units, and it
        # needs no persona_w, which act() does not have.
        with torch.no_grad():
            return torch.cat([obs, self.omega(obs)], dim=-1)

    def build(self) -> None:
        cfg = self.config
        names = cfg.feature_names
        if names is None:
            names = DEFAULT_FEATURE_NAMES if self.feature_dim == len(DEFAULT_FEATURE_NAMES) else tuple(
                f"feature{i}" for i in range(self.feature_dim))
        if len(names) != self.feature_dim:
            raise ValueError(f"SFDPOConfig.feature_names has {len(names)} names for {self.feature_dim} features")
        self.feature_names = names
        self.omega = PreferenceModel(self.obs_dim, self.feature_dim, self.n_objective, cfg.omega_hidden_sizes,
                                     cfg.objective_range, cfg.subjective_max)
        self.policy = GaussianPolicy(self.policy_input_dim, ACTION_DIM, cfg.hidden_sizes, cfg.init_log_std)
        # Successor features of the current policy: they depend on w through the policy, so the
        # critic sees the same input as the policy.
        self.feature_critic = Critic(self.policy_input_dim, cfg.hidden_sizes, out_dim=self.feature_dim)
        if cfg.social:
            self.social_critic = Critic(self.policy_input_dim, cfg.hidden_sizes)

    def build_optimizers(self) -> None:
        self.optimizers["omega"] = torch.optim.Adam(self.omega.parameters(), lr=self.config.omega_lr, eps=1e-5)

    def actor_modules(self) -> dict[str, nn.Module]:
        return {"policy": self.policy, "omega": self.omega}

    def learner_modules(self) -> dict[str, nn.Module]:
        modules: dict[str, nn.Module] = {"feature_critic": self.feature_critic}
        if self.config.social:
            modules["social_critic"] = self.social_critic
        return modules

    # --- 1. per-row quantities ---------------------------------------------------------------
    @torch.no_grad()
    def prepare(self, b: RolloutBatch) -> Prepared:
        cfg = self.config
        x = self.policy_input(b.obs, b.context)
        w = self.omega.weights(b.obs, b.persona_w)
        psi = self.feature_critic(x)
        adv_b, ret_b = gae(b.features, psi, b.done, cfg.gamma, cfg.gae_lambda)
        prep = Prepared(x=x, w=w, psi=psi, adv_b=adv_b, ret_b=ret_b, a_p=personalised_advantage(w, adv_b),
                        a_persona=personalised_advantage(b.persona_w, adv_b))
        if cfg.social:
            prep.r_s = socialised_reward(w, b.features, b.free_flow, b.group)
            prep.v_s = self.social_critic(x)
            prep.adv_s, prep.ret_s = gae(prep.r_s, prep.v_s, b.done, cfg.gamma, cfg.gae_lambda)
        return prep

    # --- 2. meta level --------------------------------------------------------------------------
    def look_ahead_loss(self, x: Tensor, actions: Tensor, logp_old: Tensor, inner_adv: Tensor,
                        outer_adv: Tensor) -> Tensor:
        """Outer PPO loss at theta' = theta - alpha grad_theta L^P(theta); differentiable in inner_adv."""
        cfg = self.config
        params = dict(self.policy.named_parameters())

        def policy_logp(p: dict[str, Tensor]) -> Tensor:
            return log_prob(functional_call(self.policy, p, (x,)), actions)

        inner = clipped_surrogate(policy_logp(params), logp_old, inner_adv, cfg.clip)
        grads = torch.autograd.grad(inner, list(params.values()), create_graph=True)
        fast = {k: v - cfg.inner_lr * g for (k, v), g in zip(params.items(), grads)}
        return clipped_surrogate(policy_logp(fast), logp_old, outer_adv, cfg.clip)

    def meta_loss(self, b: RolloutBatch, prep: Prepared, idx: Tensor) -> tuple[Tensor, Tensor]:
        """Omega's loss on minibatch rows idx, and the minibatch's mean raw A^prefer (for stats)."""
        cfg = self.config
        # A^prefer of a row needs A^P of its whole group, so Omega is evaluated (with gradient) on
        # the minibatch and its group members; the other rows keep their constant A^P.
        members, valid = members_with_self(b.group[idx])
        rows = torch.unique(torch.cat([idx, members[valid]]))
        a_p_rows = personalised_advantage(self.omega.weights(b.obs[rows], b.persona_w[rows]), prep.adv_b[rows])
        a_p = prep.a_p.index_put((rows,), a_p_rows)

        loss = torch.zeros((), device=self.device)
        if cfg.meta:
            # Outer advantages are normalised over the whole batch, as in the object level.
            outer_adv = normalize(prep.adv_s) if cfg.social else normalize(prep.a_persona)
            # The inner step uses the object level's L^P: A^P normalised, here over the minibatch
            # and with gradient through its mean and std.
            loss = loss + self.look_ahead_loss(prep.x[idx], b.actions[idx], b.logp[idx], normalize(a_p[idx]),
                                               outer_adv[idx])
        prefer = preference_advantage(a_p, b.group)[idx]
        if cfg.social:
            # Divided by the batch std of A^P so lambda_prefer does not depend on reward units.
            loss = loss - cfg.lambda_prefer * prefer.mean() / (prep.a_p.std() + 1e-8)
        return loss, prefer.mean().detach()

    def meta_update(self, b: RolloutBatch, prep: Prepared) -> dict[str, float]:
        cfg = self.config
        if not (cfg.meta or cfg.social):
            return {"meta_loss": 0.0}  # both ablations: Omega has no objective and stays fixed
        params = list(self.omega.parameters())
        total, n_steps = 0.0, 0
        for _ in range(cfg.meta_epochs):
            for idx in minibatch_indices(len(b), cfg.minibatch_size, self.generator):
                loss, _ = self.meta_loss(b, prep, idx)
                grads = torch.autograd.grad(loss, params)
                for p, g in zip(params, grads):
                    p.grad = g
                nn.utils.clip_grad_norm_(params, cfg.max_grad_norm)
                self.optimizers["omega"].step()
                total += loss.item()
                n_steps += 1
        return {"meta_loss": total / n_steps}

    # --- the iteration ----------------------------------------------------------------------------
    def update(self, batch: RolloutBatch) -> dict[str, float]:
        cfg = self.config
        b = self.check_batch(batch)

        stats = self.meta_update(b, self.prepare(b))

        # Object level with the updated Omega: its w is what the next rollout will act with, and
        # the composite policy pi(a | o, Omega(o)) has a well-defined ratio against the behaviour
        # one. Both phases use the behaviour log-probs (paper: pi_old generated the samples), so
        # L^S corrects the L^P step inside the same trust region rather than taking a second one.
        prep = self.prepare(b)
        personal = self.ppo_epochs(prep.x, b.actions, b.logp, self.prepare_advantages(prep.a_p),
                                   [CriticTarget(self.feature_critic, prep.x, prep.psi, prep.ret_b)])
        stats["loss_p"] = personal["policy_loss"]
        stats["value_loss"] = personal["value_loss"]
        stats["entropy"] = personal["entropy"]
        stats["policy_loss"] = personal["policy_loss"]
        if cfg.social:
            social = self.ppo_epochs(prep.x, b.actions, b.logp, self.prepare_advantages(prep.adv_s),
                                     [CriticTarget(self.social_critic, prep.x, prep.v_s, prep.ret_s)])
            stats["loss_s"] = social["policy_loss"]
            stats["value_loss"] += social["value_loss"]
            stats["entropy"] = social["entropy"]
            stats["policy_loss"] = 0.5 * (personal["policy_loss"] + social["policy_loss"])
            stats["social_reward_mean"] = prep.r_s.mean().item()

        stats["approx_kl"] = self.policy_kl(prep.x, b.actions, b.logp)
        # A^prefer is reported in every configuration so ablations can be compared on fairness.
        stats["prefer_adv"] = preference_advantage(prep.a_p, b.group).mean().item()
        stats["reward_mean"] = (b.persona_w * b.features).sum(dim=-1).mean().item()
        for name, value in zip(self.feature_names, prep.w.mean(dim=0).tolist()):
            stats[f"pref_w_{name}"] = value
        return stats
