"""The shared PPO core: minibatch epochs and the `Algorithm` base class (the losses: ppo_losses.py).

IPPO, CoPO and SFDPO all extend `Algorithm`; they differ in what they feed the policy (the policy
input), which rewards/critics they learn and which advantage they hand to `ppo_epochs`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import Tensor, nn

from sfdpo_sumo.algos.batch import RolloutBatch
from sfdpo_sumo.algos.compiled_policy import CompiledSampler
from sfdpo_sumo.algos.models import (
    Critic,
    GaussianPolicy,
    entropy,
    gaussian_log_prob,
    gaussian_log_prob_numpy,
    log_prob,
)
from sfdpo_sumo.algos.ppo_losses import (
    approx_kl,
    clipped_surrogate,
    clipped_value_loss,
    gae,
    minibatch_indices,
    normalize,
)
from sfdpo_sumo.retired import LAST_COMMIT

ACTION_DIM = 2  # the env's Box(-1, 1, (2,)): longitudinal acceleration, lane intent


@dataclass
class PPOConfig:
    """PPO fields shared by all three methods (same network sizes and budget for a fair comparison)."""

    lr: float = 3e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip: float = 0.2
    epochs: int = 5
    minibatch_size: int = 512
    hidden_sizes: tuple[int, ...] = (128, 128)
    # One gradient-norm clip over the policy and the critics together (CleanRL's).
    max_grad_norm: float = 0.5
    # 0.0 as in CleanRL's continuous PPO and RLlib's default (CoPO's base): the learned log-std
    # already explores, and a bonus on a state-independent std only inflates it.
    entropy_coef: float = 0.0
    value_coef: float = 0.5
    # Value clipping around the old prediction, in return units; 10.0 is RLlib's vf_clip_param
    # (what CoPO ran with). 0 disables it. Not the policy's 0.2: that would freeze critics whose
    # returns are tens of units.
    value_clip: float = 10.0
    normalize_advantages: bool = True
    # std = e^-0.5 ~ 0.6: wide enough to explore [-1, 1], narrow enough that most samples are not
    # clipped by the env (CleanRL's 0.0 puts a third of them outside the box).
    init_log_std: float = -0.5
    # The lane intent's own initial log-std: e^-2 ~ 0.14, so about 0.02 % of decisions ask for a lane
    # change until the policy learns to. At the acceleration's 0.6, 41 % of training decisions
    # changed lane while mean actions at evaluation request none: the policy learnt in traffic unlike
    # the one it is judged in, and lane changes made half its crashes (experiments/README.md).
    lane_init_log_std: float = -2.0
    device: str = "cpu"

    def __post_init__(self) -> None:
        self.hidden_sizes = tuple(int(h) for h in self.hidden_sizes)  # lists from YAML/JSON configs
        checks = {
            "lr": self.lr > 0,
            "gamma": 0 < self.gamma <= 1,
            "gae_lambda": 0 <= self.gae_lambda <= 1,
            "clip": self.clip > 0,
            "epochs": self.epochs >= 1,
            "minibatch_size": self.minibatch_size >= 1,
            "hidden_sizes": len(self.hidden_sizes) > 0 and all(h > 0 for h in self.hidden_sizes),
            "max_grad_norm": self.max_grad_norm > 0,
            "entropy_coef": self.entropy_coef >= 0,
            "value_coef": self.value_coef >= 0,
            "value_clip": self.value_clip >= 0,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"{type(self).__name__}.{name} has an invalid value: {getattr(self, name)!r}")


@dataclass
class CriticTarget:
    """One critic trained alongside the policy in `ppo_epochs`: its inputs, old predictions, targets."""

    critic: Critic
    inputs: Tensor
    old_values: Tensor
    returns: Tensor


# ---------------------------------------------------------------------------------------------
# Base class
# ---------------------------------------------------------------------------------------------


class Algorithm:
    """A parameter-shared policy for all agents, trained by PPO; subclasses add rewards and critics.

    Subclasses implement `build` (the neural networks; run under a seeded RNG), `learner_modules`, `update`,
    and, where they condition the policy on more than the observation, `context_dim`,
    `policy_input_dim`, `policy_input` and `sample_context`.
    """

    name: str = "algorithm"
    config_class: type[PPOConfig] = PPOConfig

    def __init__(
        self, obs_dim: int, feature_dim: int, n_objective: int, seed: int, config: PPOConfig | None = None
    ) -> None:
        self.config = config if config is not None else self.config_class()
        if not isinstance(self.config, self.config_class):
            raise TypeError(
                f"{type(self).__name__} needs a {self.config_class.__name__}, got {type(self.config).__name__}"
            )
        if feature_dim < 1 or not 0 < n_objective <= feature_dim:
            raise ValueError(f"need 0 < n_objective <= feature_dim, got {n_objective}, {feature_dim}")
        if obs_dim < feature_dim:
            raise ValueError(
                f"obs_dim {obs_dim} < feature_dim {feature_dim}: the observation must end with the persona weights"
            )
        self.obs_dim, self.feature_dim, self.n_objective = obs_dim, feature_dim, n_objective
        self.device = torch.device(self.config.device)
        # Own generator for action sampling and minibatch shuffling: reproducible from `seed`
        # without touching the process-wide RNG that the trainer or the env may also use.
        self.generator = torch.Generator(device=self.device)
        self.generator.manual_seed(seed)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(seed)  # network initialisation, again without leaking global state
            self.build()
        for module in [*self.actor_modules().values(), *self.learner_modules().values()]:
            module.to(self.device)
        # One Adam for the policy and the critics (no shared trunk, so one optimizer equals
        # separate ones apart from the joint gradient-norm clip, as in CleanRL).
        ppo_params = [
            p for m in [self.policy, *self.learner_modules().values()] for p in m.parameters() if p.requires_grad
        ]
        self.optimizers: dict[str, torch.optim.Optimizer] = {
            "ppo": torch.optim.Adam(ppo_params, lr=self.config.lr, eps=1e-5)
        }
        self.build_optimizers()

    # --- to be provided by subclasses --------------------------------------------------------
    policy: GaussianPolicy

    def build(self) -> None:
        raise NotImplementedError

    def build_optimizers(self) -> None:
        """Add method-specific optimizers to self.optimizers (CoPO's LCF, SFDPO's Omega)."""

    def learner_modules(self) -> dict[str, nn.Module]:
        """Modules the learner needs but rollout workers do not (critics)."""
        raise NotImplementedError

    def actor_modules(self) -> dict[str, nn.Module]:
        """Modules a rollout worker needs to act."""
        return {"policy": self.policy}

    def update(self, batch: RolloutBatch) -> dict[str, float]:
        """One update on a batch, sampled by the current actor weights."""
        raise NotImplementedError

    @property
    def context_dim(self) -> int:
        return 0

    @property
    def policy_input_dim(self) -> int:
        return self.obs_dim + self.context_dim

    def policy_input(self, obs: Tensor, context: Tensor) -> Tensor:
        return torch.cat([obs, context], dim=-1)

    def sample_context(self, n_agents: int, rng: np.random.Generator) -> np.ndarray:
        return np.zeros((n_agents, self.context_dim), dtype=np.float32)

    def mean_action_context(self, context: np.ndarray) -> np.ndarray:
        """The context mean actions (`deterministic=True`) act with: the agent's own draw (CoPO's
        LCF); SFDPO's replaces its noise with Omega's mean."""
        return context

    def make_policy(self) -> GaussianPolicy:
        """The Gaussian policy over (acceleration, lane intent), the same for every method."""
        cfg = self.config
        return GaussianPolicy(
            self.policy_input_dim, ACTION_DIM, cfg.hidden_sizes, (cfg.init_log_std, cfg.lane_init_log_std)
        )

    def make_critic(self, out_dim: int = 1) -> Critic:
        """A critic on the policy's input, the same size for every method."""
        return Critic(self.policy_input_dim, self.config.hidden_sizes, out_dim)

    # --- acting -------------------------------------------------------------------------------
    @property
    def optimizer(self) -> torch.optim.Optimizer:
        return self.optimizers["ppo"]

    @torch.inference_mode()
    def act(
        self,
        obs: np.ndarray,
        context: np.ndarray,
        deterministic: bool = False,
        acting_context: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Actions [A, 2] (unclipped Gaussian samples, or the mean) and their log-probs [A].

        Called once per decision with a handful of agents, so torch's per-call costs dominate: no
        autograd bookkeeping (inference mode), no distribution object and the sampling finished in
        numpy (`gaussian_log_prob_numpy` gives the value `log_prob(self.policy(x), actions)` gives,
        bit for bit; tests/test_algos.py checks both against the Normal). `acting_context`, where
        given, is `self.acting_context(obs, context, deterministic)` made earlier (a rollout makes
        it once per agent and episode), and then `context` is not read.
        """
        if deterministic:
            context = self.mean_action_context(context)
        mean_t, std_t = self._acting_mean_and_std(obs, context, acting_context)
        # After the MLP, numpy: in a rollout worker each torch call costs several microseconds more
        # than a numpy one on these few numbers, and the operations are exactly rounded in both.
        mean, std, log_of_std = mean_t.cpu().numpy(), std_t.cpu().numpy(), std_t.log().cpu().numpy()
        if deterministic:
            actions = mean
        else:
            noise = torch.randn(mean_t.shape, generator=self.generator, device=self.device).cpu().numpy()
            actions = mean + std * noise
        return actions, gaussian_log_prob_numpy(mean, std, log_of_std, actions)

    def compiled_sampler(self) -> CompiledSampler | None:
        """`act`'s sampled actions from a compiled copy of the policy as it is now, for a rollout that
        acts many times with the same weights (None where the policy is not on the CPU). Its numbers
        differ from act's in their last bits (algos/compiled_policy.py), and its noise comes from a
        numpy generator seeded here from this algorithm's."""
        if self.device.type != "cpu":
            return None
        seed = int(torch.randint(0, 2**62, (), generator=self.generator))
        return CompiledSampler(self.policy, np.random.default_rng(seed))

    @torch.inference_mode()
    def log_prob(self, obs: np.ndarray, context: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Log-probs [A] of given actions [A, 2] under the acting policy (as `act` computes its own)."""
        mean, std = self._acting_mean_and_std(obs, context)
        actions_t = torch.as_tensor(np.asarray(actions), dtype=torch.float32, device=self.device)
        return gaussian_log_prob(mean, std, actions_t).cpu().numpy()

    @torch.inference_mode()
    def acting_context(self, obs: np.ndarray, context: np.ndarray, deterministic: bool = False) -> np.ndarray:
        """[A, policy_input_dim - obs_dim]: what the acting policy's input holds besides each agent's
        observation (`policy_input`'s tail). It is made of the agent's context and, for SFDPO, the
        persona that ends its observation, both fixed for its episode, through weights that stay as
        they are while a rollout acts: so a rollout makes it once per agent when the agent appears
        and hands it to `act`, instead of running it (SFDPO: Omega's MLP) at every decision."""
        if deterministic:
            context = self.mean_action_context(context)
        obs_t, ctx_t = self._acting_tensors(obs, context)
        return self.policy_input(obs_t, ctx_t)[:, self.obs_dim :].cpu().numpy()

    def _acting_tensors(self, obs: np.ndarray, context: np.ndarray) -> tuple[Tensor, Tensor]:
        obs_t = torch.as_tensor(np.asarray(obs), dtype=torch.float32, device=self.device)
        if obs_t.dim() != 2 or obs_t.shape[1] != self.obs_dim:
            raise ValueError(f"act: obs must be [A, {self.obs_dim}], got {tuple(obs_t.shape)}")
        ctx_t = torch.as_tensor(np.asarray(context), dtype=torch.float32, device=self.device)
        return obs_t, ctx_t.reshape(obs_t.shape[0], self.context_dim)

    def _acting_mean_and_std(
        self, obs: np.ndarray, context: np.ndarray, acting_context: np.ndarray | None = None
    ) -> tuple[Tensor, Tensor]:
        """The acting policy's Gaussian for these agents (act and log_prob, in inference mode): the
        mean [A, 2] and the std [2] (GaussianPolicy.acting_mean_and_std)."""
        if acting_context is None:
            return self.policy.acting_mean_and_std(self.policy_input(*self._acting_tensors(obs, context)))
        x_np = np.concatenate([obs, acting_context], axis=1, dtype=np.float32)
        # from_numpy: a third of as_tensor's cost with dtype and device to check (the same values).
        x = torch.from_numpy(x_np) if self.device.type == "cpu" else torch.as_tensor(x_np, device=self.device)
        if x.shape[1] != self.policy_input_dim:
            raise ValueError(
                f"act: obs and acting_context must make [A, {self.policy_input_dim}], got {tuple(x.shape)}"
            )
        return self.policy.acting_mean_and_std(x)

    # --- the PPO update shared by all methods ------------------------------------------------
    def ppo_epochs(
        self,
        policy_inputs: Tensor,
        actions: Tensor,
        logp_old: Tensor,
        advantages: Tensor,
        critics: Sequence[CriticTarget],
    ) -> dict[str, float]:
        """`epochs` passes of shuffled minibatches on clipped surrogate + value losses.

        advantages are used as given (callers normalise them where the config says so).
        """
        cfg = self.config
        params = [p for group in self.optimizer.param_groups for p in group["params"]]
        totals = {"policy_loss": 0.0, "value_loss": 0.0, "entropy": 0.0}
        n_updates = 0
        for _ in range(cfg.epochs):
            for idx in minibatch_indices(len(actions), cfg.minibatch_size, self.generator):
                dist = self.policy(policy_inputs[idx])
                pg_loss = clipped_surrogate(log_prob(dist, actions[idx]), logp_old[idx], advantages[idx], cfg.clip)
                ent = entropy(dist).mean()
                v_loss = sum(
                    (
                        clipped_value_loss(c.critic(c.inputs[idx]), c.old_values[idx], c.returns[idx], cfg.value_clip)
                        for c in critics
                    ),
                    torch.zeros((), device=self.device),
                )
                loss = pg_loss - cfg.entropy_coef * ent + cfg.value_coef * v_loss
                self.optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(params, cfg.max_grad_norm)
                self.optimizer.step()
                totals["policy_loss"] += pg_loss.item()
                totals["value_loss"] += v_loss.item()
                totals["entropy"] += ent.item()
                n_updates += 1
        return {k: v / n_updates for k, v in totals.items()}

    def prepare_advantages(self, advantages: Tensor) -> Tensor:
        return normalize(advantages) if self.config.normalize_advantages else advantages

    @torch.no_grad()
    def policy_kl(self, policy_inputs: Tensor, actions: Tensor, logp_old: Tensor) -> float:
        """approx KL between the acting policy and the current one, on the whole batch."""
        return approx_kl(log_prob(self.policy(policy_inputs), actions), logp_old).item()

    def check_batch(self, batch: RolloutBatch) -> RolloutBatch:
        batch.validate(self.obs_dim, self.feature_dim, self.context_dim)
        return batch.to(self.device)

    # --- state ---------------------------------------------------------------------------------
    def actor_state_dict(self) -> dict[str, Any]:
        return {name: m.state_dict() for name, m in self.actor_modules().items()}

    def load_actor_state_dict(self, state: dict[str, Any]) -> None:
        modules = self.actor_modules()
        if set(state) != set(modules):
            raise ValueError(f"{self.name}: actor state has {sorted(state)}, expected {sorted(modules)}")
        for name, m in modules.items():
            m.load_state_dict(state[name])

    def state_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "config": dataclasses.asdict(self.config),
            "actor": self.actor_state_dict(),
            "learner": {name: m.state_dict() for name, m in self.learner_modules().items()},
            "optimizers": {name: o.state_dict() for name, o in self.optimizers.items()},
            "generator": self.generator.get_state(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("name") != self.name:
            raise ValueError(f"checkpoint is for {state.get('name')!r}, not {self.name!r}")
        # Older checkpoints hold an "average" entry (a retired setting's running average of the actor's
        # weights): empty unless the run averaged, which today's learner cannot go on doing.
        if state.get("average", {}).get("actor") is not None:
            raise ValueError(
                f"{self.name}: this checkpoint keeps a running average of the actor's weights, a retired "
                f"setting; check out commit {LAST_COMMIT} to resume it"
            )
        self.load_actor_state_dict(state["actor"])
        learners = self.learner_modules()
        if set(state["learner"]) != set(learners):
            raise ValueError(
                f"{self.name}: checkpoint has critics {sorted(state['learner'])}, this config "
                f"has {sorted(learners)} (was it trained with other switches?)"
            )
        for name, m in learners.items():
            m.load_state_dict(state["learner"][name])
        for name, o in self.optimizers.items():
            o.load_state_dict(state["optimizers"][name])
        self.generator.set_state(state["generator"])


def config_field_names(config_class: type[PPOConfig]) -> list[str]:
    return [f.name for f in dataclasses.fields(config_class)]


__all__ = [
    "ACTION_DIM",
    "PPOConfig",
    "Algorithm",
    "CriticTarget",
    "gae",
    "normalize",
    "clipped_surrogate",
    "clipped_value_loss",
    "approx_kl",
    "minibatch_indices",
    "config_field_names",
]
