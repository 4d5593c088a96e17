"""SFDPO: socially friendly driving policy optimisation (our concrete reading of the extended abstract).

Two learners share each batch. The base policy pi_theta(a | o, w) drives; the preference model Omega
is a stochastic policy over the reward weights w: every agent draws its w from Omega once per
episode, drives with it (the policy sees it) and is trained on the reward w . B (eq. 1).

Per iteration:
  1. prepare (no gradient): the w each agent drove with (re-drawn from the noise stored as its
     context), per-feature GAE A^B from a successor-feature critic, personalised advantage
     A^P = w . A^B; socialised reward by loss sharing in the interaction group, a crash's cost kept
     by its collider; socialised critic -> A^S; Omega's advantage A^prefer: how much better than
     expected the worst-off member of the agent's group came out.
  2. meta level (Omega's update): Omega descends  L^S(theta'(Omega)) + lambda_prefer L^prefer,
     theta' = theta - alpha grad L^P(theta, Omega) one differentiable inner step, the outer L^S on
     the batch's A^S (at the weights the agents drove with: `outer_advantage`, so Omega is judged
     by what its weights teach the policy, not by reshaping the yardstick), L^prefer Omega's
     clipped surrogate on A^prefer with the sampled w as Omega's action. The inner step and the
     outer loss use disjoint minibatches (`meta_minibatches`).
  3. object level, sequential: ceil(epochs/2) PPO passes on L^P (eq. 2), then the other
     floor(epochs/2) on L^S (eq. 3's first term): `epochs` passes in all, as IPPO and CoPO take.

The reading of eq. 3's preference term, -lambda_prefer E[min(A^prefer)]. The earlier reading raised
min_j w . A^B_j through w with A^B held fixed; its gradient w.r.t. w is the worst-off member's A^B,
so it only rescaled weights (a weight on a negative advantage went down: courtesy fell 0.50 to
0.08-0.21 in runs without the meta level) whatever the weights did to anyone's driving. Here the
"min(...)" of eq. 3 is read as the same min(rho A, clip(rho) A) as the term before it, with rho
Omega's likelihood ratio of the weights it sampled, and A^prefer as the group's max-min advantage
(`preference_advantage`: the min over the members' outcomes, less a baseline). Omega then learns
which weights, once driven with, leave the worst-off member better off: behaviour, not rescaling.
Two choices keep the rescaling out of this estimator too, explained where they are made (`prepare`):
the yardstick is each member's persona reward, not the sampled w (else a weight is judged by its own
scale), and the baseline is the critic at Omega's mean weights (a critic that sees the sampled w
explains its effect away).

Where the abstract is silent, the choice and its reason are written where it is made.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor, nn

from sfdpo_sumo.algos.batch import RolloutBatch
from sfdpo_sumo.algos.ppo import Algorithm, CriticTarget, PPOConfig
from sfdpo_sumo.algos.ppo_losses import clipped_surrogate, gae, normalize
from sfdpo_sumo.algos.sfdpo_meta import GradientLog, look_ahead_loss, meta_minibatches
from sfdpo_sumo.algos.sfdpo_preferences import (
    OMEGA_LOG_STD_BOUNDS,
    PreferenceModel,
    collided,
    crash_cost,
    personalised_advantage,
    preference_advantage,
    socialised_reward,
)
from sfdpo_sumo.feature_names import FEATURES

# Feature order of the environment (sfdpo_sumo/feature_names.py): 4 objective, then 2 subjective.
DEFAULT_FEATURE_NAMES = FEATURES


@dataclass
class SFDPOConfig(PPOConfig):
    omega_hidden_sizes: tuple[int, ...] = (64, 64)  # "a small network"
    omega_lr: float = 3e-4
    # Initial std of Omega's Gaussian over the weights' logits: 0.5 spreads a mid-range subjective
    # weight over about 0.38-0.62 (one std): wide enough for the preference surrogate to compare
    # weights, narrow enough that training meets weights near the mean that evaluation uses.
    omega_init_std: float = 0.5
    # Objective weights = persona weight * (1 + objective_range * tanh(z)). Default 0: the objective
    # weights are the persona's own and Omega learns only the subjective ones, as the paper puts it
    # (2.3: "the main challenge ... is the acquisition of the weights of subjective driving
    # features"). The rescaling measured with 0.5 (safety weight 5 -> 2.8 in 40 iterations) was the
    # old preference term's; the surrogate below judges draws by the persona reward, not by their own
    # scale, so it should not repeat it, but that is untried on the crossing and 0 stays the default.
    objective_range: float = 0.0
    # Subjective weights are what the socialised model must acquire (paper 2.3): learned freely in
    # [0, subjective_max]. Non-negative: courtesy and harmony are goods, never to be avoided.
    subjective_max: float = 1.0
    # alpha of the inner step. The meta-gradient is first-order in alpha and Omega's Adam rescales
    # it, so alpha mostly sets how far the look-ahead policy moves before clipping cuts the outer
    # gradient. Measured on a crossing batch (fresh policy): at 0.1, KL(theta || theta') = 0.05 on the
    # outer rows, already 5-10x the object level's whole update (approx_kl 0.005-0.01), so no larger.
    inner_lr: float = 0.1
    # lambda_prefer of eq. 3, on Omega's clipped surrogate of the batch-normalised A^prefer. The
    # meta-gradient is second order (alpha times a product of policy gradients): on a crossing batch
    # its norm was 1.2e-3 against 3e-2 for the surrogate at lambda 0.1, which left the meta level
    # ~1/25 of Omega's step. 0.005 puts the two at a comparable size (progress.csv logs both norms).
    lambda_prefer: float = 0.005
    meta_epochs: int = 1  # passes over the batch in minibatches, one Omega step each
    # The outer L^S's advantage. "fixed": A^S at the weights the agents drove with, so Omega moves
    # L^S only through the inner step theta'(Omega), that is through what its weights teach the
    # policy. "differentiable" (until 2026-12-25): A^S recomputed from Omega's w with gradient, the
    # literal L^S(theta'(Omega), Omega); Omega could then lower L^S by reshaping A^S to fit the inner
    # step on the outer rows, with no change of behaviour at all.
    outer_advantage: str = "fixed"
    # Ablations.
    # meta=False: no look-ahead; Omega follows only the preference surrogate (with social), or
    #   stays at its initialisation (without social).
    meta: bool = True
    # social=False: no socialised reward, critic or L^S passes, no groups, no preference term. The
    #   meta level's outer loss becomes the persona's own PPO loss (advantage persona_w . A^B):
    #   Omega then learns weights that make the policy better at the persona's true objective (an
    #   LIIR-style learned intrinsic reward, paper ref. [6]) instead of the group's socialised one.
    social: bool = True
    feature_names: tuple[str, ...] | None = None  # None: DEFAULT_FEATURE_NAMES when F == 6, else feature<i>

    def __post_init__(self) -> None:
        super().__post_init__()
        self.omega_hidden_sizes = tuple(int(h) for h in self.omega_hidden_sizes)
        if self.feature_names is not None:
            self.feature_names = tuple(str(n) for n in self.feature_names)
        low, high = (math.exp(b) for b in OMEGA_LOG_STD_BOUNDS)
        checks = {
            "omega_hidden_sizes": len(self.omega_hidden_sizes) > 0 and all(h > 0 for h in self.omega_hidden_sizes),
            "omega_lr": self.omega_lr > 0,
            "omega_init_std": low <= self.omega_init_std <= high,
            "objective_range": 0 <= self.objective_range <= 1,
            "subjective_max": self.subjective_max > 0,
            "inner_lr": self.inner_lr > 0,
            "lambda_prefer": self.lambda_prefer >= 0,
            "meta_epochs": self.meta_epochs >= 1,
            "outer_advantage": self.outer_advantage in ("fixed", "differentiable"),
            # The passes are split between L^P and L^S; one pass would leave L^S none.
            "epochs": self.epochs >= 2 or not self.social,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"SFDPOConfig.{name} has an invalid value: {getattr(self, name)!r}")


@dataclass
class Prepared:
    """Per-row quantities of one batch under the behaviour Omega and the critics (no gradient)."""

    persona: Tensor  # [N, F] Omega's input (the persona part of obs)
    z: Tensor  # [N, D] the weights' logits each agent drove with: Omega's actions
    omega_logp: Tensor  # [N] their log-probs under the behaviour Omega
    x: Tensor  # policy input cat(obs, squash(z))
    w: Tensor  # [N, F] preference weights
    psi: Tensor  # [N, F] successor-feature predictions
    adv_b: Tensor  # [N, F] per-feature GAE
    ret_b: Tensor  # [N, F] per-feature returns
    a_p: Tensor  # [N] personalised advantage
    a_persona: Tensor  # [N] persona_w . A^B: the env reward's advantage (social=False outer loss)
    prefer: Tensor  # [N] A^prefer, raw
    r_s: Tensor | None = None  # [N] socialised reward
    v_s: Tensor | None = None
    adv_s: Tensor | None = None
    ret_s: Tensor | None = None


class SFDPO(Algorithm):
    name = "sfdpo"
    config_class = SFDPOConfig
    config: SFDPOConfig

    # --- the context: Omega's noise ----------------------------------------------------------
    @property
    def context_dim(self) -> int:
        # From the config, not from self.omega: make_policy() asks before Omega may exist.
        learned_objective = self.n_objective if self.config.objective_range > 0 else 0
        return self.feature_dim - self.n_objective + learned_objective

    def sample_context(self, n_agents: int, rng: np.random.Generator) -> np.ndarray:
        # The context is Omega's standard-normal noise, not w itself: sample_context does not see the
        # persona, and w = squash(mean(persona) + std * noise) is re-made from it exactly wherever
        # needed. That needs the Omega that sampled the batch: the one that updates on it (actor
        # weights sent every iteration, one update per batch).
        return rng.standard_normal((n_agents, self.context_dim)).astype(np.float32)

    def persona(self, obs: Tensor) -> Tensor:
        return obs[:, -self.feature_dim :]  # the observation ends with the persona (Algorithm.__init__ checks)

    def policy_input(self, obs: Tensor, context: Tensor) -> Tensor:
        # The policy sees the sampled weights as Omega's normalised outputs rather than w in reward
        # units: given the persona already in obs that is the same information, it is well scaled
        # whatever the reward units, and it needs no persona_w, which act() does not have. Detached:
        # the draw is Omega's action, fixed once taken; Omega learns from what it led to.
        with torch.no_grad():
            return torch.cat([obs, self.omega.squash(self.omega.sample(self.persona(obs), context))], dim=-1)

    def mean_action_context(self, context: np.ndarray) -> np.ndarray:
        # Mean actions (evaluation, validation) go with Omega's mean weights: zero noise.
        return np.zeros_like(np.asarray(context, dtype=np.float32))

    # --- neural networks ------------------------------------------------------------------------
    def build(self) -> None:
        cfg = self.config
        # Omega's summed meta- and preference gradients of the last update, for their agreement
        # with the next one's (progress only: not saved, so a resumed run's first update reads 0).
        self._last_batch_gradient: dict[str, Tensor] = {}
        names = cfg.feature_names
        if names is None:
            names = (
                DEFAULT_FEATURE_NAMES
                if self.feature_dim == len(DEFAULT_FEATURE_NAMES)
                else tuple(f"feature{i}" for i in range(self.feature_dim))
            )
        if len(names) != self.feature_dim:
            raise ValueError(f"SFDPOConfig.feature_names has {len(names)} names for {self.feature_dim} features")
        self.feature_names = names
        # Without a safety feature there is no crash to keep with its collider.
        self.safety = names.index("safety") if "safety" in names else None
        self.omega = PreferenceModel(
            self.feature_dim,
            self.n_objective,
            cfg.omega_hidden_sizes,
            cfg.objective_range,
            cfg.subjective_max,
            cfg.omega_init_std,
        )
        self.policy = self.make_policy()
        # Successor features of the current policy: they depend on w through the policy, so the
        # critic sees the same input as the policy. Same sizes as the other methods' critics.
        self.feature_critic = self.make_critic(out_dim=self.feature_dim)
        if cfg.social:
            self.social_critic = self.make_critic()

    def build_optimizers(self) -> None:
        # eps 1e-8, not the object level's 1e-5: Omega's gradients are small (norms ~1e-3 over ~4700
        # parameters, i.e. ~2e-5 each), and an eps of their size would shrink its steps.
        self.optimizers["omega"] = torch.optim.Adam(self.omega.parameters(), lr=self.config.omega_lr, eps=1e-8)

    def actor_modules(self) -> dict[str, nn.Module]:
        return {"policy": self.policy, "omega": self.omega}

    def learner_modules(self) -> dict[str, nn.Module]:
        modules: dict[str, nn.Module] = {"feature_critic": self.feature_critic}
        if self.config.social:
            modules["social_critic"] = self.social_critic
        return modules

    # --- 1. per-row quantities ---------------------------------------------------------------
    def kept_cost(self, w: Tensor, b: RolloutBatch) -> Tensor | None:
        """What each row keeps out of the loss sharing: its crash cost (the safety feature times its
        safety weight), which stays whole with the agent that crashed (None: no safety feature)."""
        if self.safety is None:
            return None
        return crash_cost(w, b.features, b.done, self.safety)

    @torch.no_grad()
    def prepare(self, b: RolloutBatch) -> Prepared:
        """Per-row quantities of the batch: the draws, the weights and the policy input rebuilt from
        the noise through Omega (the one that sampled the batch), as the agents had them, and its
        log-probs of the draws, the old ones of Omega's surrogate."""
        cfg = self.config
        omega = self.omega
        persona = self.persona(b.obs)
        z = omega.sample(persona, b.context)
        x = torch.cat([b.obs, omega.squash(z)], dim=-1)
        w = omega.weights(z, b.persona_w)
        psi = self.feature_critic(x)
        adv_b, ret_b = gae(b.features, psi, b.done, cfg.gamma, cfg.gae_lambda)

        # Omega's yardstick. Each member is judged by its persona reward (the env's reward), not by
        # the w it drew: with w . A^B the sampled weight scales its own score, and a surrogate on
        # it re-learns the rescaling (a member picked as the group's minimum tends to have negative
        # A^B, so smaller draws score better). The baseline is the feature critic at Omega's MEAN
        # weights: a critic given the drawn w predicts that draw's effect and the advantage loses it.
        psi_mean = self.feature_critic(torch.cat([b.obs, omega.squash(omega.mean(persona))], dim=-1))
        _, ret_mean = gae(b.features, psi_mean, b.done, cfg.gamma, cfg.gae_lambda)
        prefer = preference_advantage(
            (b.persona_w * ret_mean).sum(dim=-1), (b.persona_w * psi_mean).sum(dim=-1), b.group
        )

        prep = Prepared(
            persona=persona,
            z=z,
            omega_logp=omega.log_prob(persona, z),
            x=x,
            w=w,
            psi=psi,
            adv_b=adv_b,
            ret_b=ret_b,
            a_p=personalised_advantage(w, adv_b),
            a_persona=personalised_advantage(b.persona_w, adv_b),
            prefer=prefer,
        )
        if cfg.social:
            prep.r_s = socialised_reward(w, b.features, b.free_flow, b.group, self.kept_cost(w, b))
            prep.v_s = self.social_critic(x)
            prep.adv_s, prep.ret_s = gae(prep.r_s, prep.v_s, b.done, cfg.gamma, cfg.gae_lambda)
        return prep

    # --- 2. meta level --------------------------------------------------------------------------

    def meta_loss(self, b: RolloutBatch, prep: Prepared, outer: Tensor, inner: Tensor) -> Tensor:
        """L^S(theta'(Omega), Omega) on rows `outer`, the inner step taken on rows `inner`."""
        cfg = self.config
        # Omega's weights with gradient through the re-parameterised draw: equal to the weights the
        # agents drove with, so the derivative is taken where the batch was sampled (the mean would
        # differentiate at weights nobody drove with), and it reaches the std too.
        w = self.omega.weights(self.omega.sample(prep.persona, b.context), b.persona_w)
        # The inner step is the object level's L^P: A^P normalised, here over the inner rows and
        # with gradient through their mean and std.
        inner_adv = normalize(personalised_advantage(w[inner], prep.adv_b[inner]))
        if cfg.social and cfg.outer_advantage == "fixed":
            assert prep.adv_s is not None  # prepared whenever cfg.social
            outer_adv = normalize(prep.adv_s[outer])
        elif cfg.social:
            # r^S of all rows (a row's A^S needs its trajectory's later rewards, and r^S needs the
            # group's w), then GAE with the socialised critic's values held fixed: linear in r^S.
            r_s = socialised_reward(w, b.features, b.free_flow, b.group, self.kept_cost(w, b))
            assert prep.v_s is not None  # prepared whenever cfg.social
            adv_s, _ = gae(r_s, prep.v_s, b.done, cfg.gamma, cfg.gae_lambda)
            # Normalised over the outer rows WITH gradient: a w that only shifts or scales A^S leaves
            # the outer loss unchanged, so Omega cannot win by rescaling the socialised reward.
            outer_adv = normalize(adv_s[outer])
        else:
            outer_adv = normalize(prep.a_persona[outer])
        return look_ahead_loss(
            self.policy,
            cfg.clip,
            cfg.inner_lr,
            (prep.x[inner], b.actions[inner], b.logp[inner], inner_adv),
            (prep.x[outer], b.actions[outer], b.logp[outer], outer_adv),
        )

    def preference_loss(self, prep: Prepared, advantages: Tensor, rows: Tensor) -> Tensor:
        """Eq. 3's -E[min(A^prefer)] read as Omega's clipped surrogate, the drawn logits its actions.

        All rows of a trajectory share one draw, so one ratio: the surrogate sums A^prefer over the
        episode's interaction steps (the draw's effect on every group the agent was in).
        """
        logp = self.omega.log_prob(prep.persona[rows], prep.z[rows])
        return clipped_surrogate(logp, prep.omega_logp[rows], advantages[rows], self.config.clip)

    def meta_update(self, b: RolloutBatch, prep: Prepared) -> dict[str, float]:
        """Omega's steps on the meta objective and the preference surrogate, and how their gradients
        behaved (GradientLog)."""
        cfg = self.config
        params = list(self.omega.parameters())
        log = GradientLog(params, self._last_batch_gradient)
        if not (cfg.meta or cfg.social):
            return log.stats()  # both ablations: Omega has no objective and stays fixed
        prefer_adv = normalize(prep.prefer)  # over the batch, as the object level's advantages

        def gradient(loss: Tensor) -> list[Tensor]:
            grads = torch.autograd.grad(loss, params, allow_unused=True)
            return [torch.zeros_like(p) if g is None else g for p, g in zip(params, grads)]

        for _ in range(cfg.meta_epochs):
            for outer, inner in meta_minibatches(len(b), cfg.minibatch_size, self.generator):
                g_meta = [torch.zeros_like(p) for p in params]
                g_prefer = [torch.zeros_like(p) for p in params]
                if cfg.meta:
                    loss = self.meta_loss(b, prep, outer, inner)
                    g_meta = gradient(loss)
                    log.totals["meta_loss"] += loss.item()
                if cfg.social:
                    loss = cfg.lambda_prefer * self.preference_loss(prep, prefer_adv, outer)
                    g_prefer = gradient(loss)
                    log.totals["prefer_loss"] += loss.item()
                log.record(g_meta, g_prefer)
                for p, gm, gp in zip(params, g_meta, g_prefer):
                    p.grad = gm + gp
                nn.utils.clip_grad_norm_(params, cfg.max_grad_norm)
                self.optimizers["omega"].step()
        return log.stats()

    # --- 3. object level ----------------------------------------------------------------------
    def ppo_passes(
        self,
        passes: int,
        x: Tensor,
        actions: Tensor,
        logp: Tensor,
        advantages: Tensor,
        critics: list[CriticTarget],
    ) -> dict[str, float]:
        """`ppo_epochs` for `passes` passes (it reads the count from the config, so lend it that)."""
        epochs = self.config.epochs
        self.config.epochs = passes
        try:
            return self.ppo_epochs(x, actions, logp, advantages, critics)
        finally:
            self.config.epochs = epochs

    # --- the iteration ----------------------------------------------------------------------------
    def update(self, batch: RolloutBatch) -> dict[str, float]:
        cfg = self.config
        b = self.check_batch(batch)
        prep = self.prepare(b)
        stats = self.meta_update(b, prep)

        # Object level on the weights the agents drove with: the policy's input is Omega's action,
        # fixed once taken, so Omega's update above leaves it alone. Both phases use the behaviour
        # log-probs (paper: pi_old generated the samples), so L^S corrects the L^P step inside the
        # same trust region rather than taking a second one. Budget: `epochs` passes in all, as
        # IPPO and CoPO, the first ceil(epochs/2) on L^P (eq. 2), the rest on L^S (eq. 3). Every
        # critic trains in every pass, so each gets `epochs` passes too.
        critics = [CriticTarget(self.feature_critic, prep.x, prep.psi, prep.ret_b)]
        if cfg.social:
            assert prep.v_s is not None and prep.ret_s is not None  # prepared whenever cfg.social
            critics.append(CriticTarget(self.social_critic, prep.x, prep.v_s, prep.ret_s))
        personal_passes = -(-cfg.epochs // 2) if cfg.social else cfg.epochs
        personal = self.ppo_passes(
            personal_passes, prep.x, b.actions, b.logp, self.prepare_advantages(prep.a_p), critics
        )
        stats["loss_p"] = personal["policy_loss"]
        stats["value_loss"] = personal["value_loss"]
        stats["entropy"] = personal["entropy"]
        stats["policy_loss"] = personal["policy_loss"]
        if cfg.social:
            assert prep.adv_s is not None and prep.r_s is not None  # prepared whenever cfg.social
            social_passes = cfg.epochs - personal_passes
            social = self.ppo_passes(
                social_passes, prep.x, b.actions, b.logp, self.prepare_advantages(prep.adv_s), critics
            )
            stats["loss_s"] = social["policy_loss"]
            stats["value_loss"] = (
                personal_passes * personal["value_loss"] + social_passes * social["value_loss"]
            ) / cfg.epochs
            stats["entropy"] = social["entropy"]
            stats["policy_loss"] = (
                personal_passes * personal["policy_loss"] + social_passes * social["policy_loss"]
            ) / cfg.epochs
            stats["social_reward_mean"] = prep.r_s.mean().item()
        if self.safety is not None:
            stats["crash_rows"] = float(collided(b.features, b.done, self.safety).sum().item())

        stats["approx_kl"] = self.policy_kl(prep.x, b.actions, b.logp)
        # A^prefer is reported in every configuration so ablations can be compared on fairness.
        stats["prefer_adv"] = prep.prefer.mean().item()
        stats["reward_mean"] = (b.persona_w * b.features).sum(dim=-1).mean().item()
        # Omega after its update: the mean weights the next rollout draws around (and evaluation uses).
        with torch.no_grad():
            mean_w = self.omega.weights(self.omega.mean(prep.persona), b.persona_w).mean(dim=0)
            std = self.omega.std()
        for name, value in zip(self.feature_names, mean_w.tolist()):
            stats[f"pref_w_{name}"] = value
        learned = self.feature_names[self.n_objective - self.omega.n_learned_objective :]
        for name, value in zip(learned, std.tolist()):
            stats[f"pref_std_{name}"] = value  # in logit units
        return stats
