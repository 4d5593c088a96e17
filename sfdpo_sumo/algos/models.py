"""Neural networks shared by the three methods: MLPs, the Gaussian policy and critics (torch modules)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import torch
from torch import Tensor, nn
from torch.distributions import Normal
from torch.nn import functional as F


def layer_init(layer: nn.Linear, gain: float = math.sqrt(2.0)) -> nn.Linear:
    """Orthogonal weights, zero bias (the PPO implementation details of Engstrom et al. / CleanRL)."""
    nn.init.orthogonal_(layer.weight, gain)
    nn.init.zeros_(layer.bias)
    return layer


def mlp(in_dim: int, hidden_sizes: Sequence[int], out_dim: int, out_gain: float = 1.0) -> nn.Sequential:
    """Tanh MLP; out_gain scales the last layer's init (0.01 for a policy mean, 1.0 for critics)."""
    layers: list[nn.Module] = []
    last = in_dim
    for size in hidden_sizes:
        layers += [layer_init(nn.Linear(last, size)), nn.Tanh()]
        last = size
    layers.append(layer_init(nn.Linear(last, out_dim), gain=out_gain))
    return nn.Sequential(*layers)


class GaussianPolicy(nn.Module):
    """Diagonal Gaussian: the mean from an MLP, a state-independent log-std per action dimension
    (learned, or set from outside by a schedule)."""

    def __init__(
        self, in_dim: int, action_dim: int, hidden_sizes: Sequence[int], init_log_std: float | Sequence[float]
    ) -> None:
        super().__init__()
        self.mean = mlp(in_dim, hidden_sizes, action_dim, out_gain=0.01)  # near-zero initial mean
        initial = torch.as_tensor(init_log_std, dtype=torch.float32).expand(action_dim).clone()
        self.log_std = nn.Parameter(initial)

    def forward(self, x: Tensor) -> Normal:
        return Normal(*self.mean_and_std(x))

    def mean_and_std(self, x: Tensor) -> tuple[Tensor, Tensor]:
        """The distribution's parameters without building it."""
        mean = self.mean(x)
        return mean, self.log_std.exp().expand_as(mean)

    def acting_mean_and_std(self, x: Tensor) -> tuple[Tensor, Tensor]:
        """`mean_and_std` for acting (no autograd, a handful of rows, once per decision): the same
        kernels on the same values, so the same numbers bit for bit, without nn.Module's call
        machinery around every layer, and the std as its [action_dim] vector, which broadcasts
        against the mean to the values the expanded std holds. In a rollout worker every torch
        call runs after SUMO's steps have evicted it from the caches, and acting cost several times
        what it costs in a loop of its own (`experiments/probes/sampling.py worker` times it there)."""
        for layer in self.mean:
            if type(layer) is nn.Linear:
                x = F.linear(x, layer.weight, layer.bias)
            elif type(layer) is nn.Tanh:
                x = torch.tanh(x)
            else:
                x = layer(x)
        return x, self.log_std.exp()


def log_prob(dist: Normal, actions: Tensor) -> Tensor:
    """Joint log-prob of the action vector (independent dimensions): [N, A] -> [N]."""
    return dist.log_prob(actions).sum(dim=-1)


# log(sqrt(2 pi)), the Gaussian density's constant, computed as torch.distributions.Normal computes it.
LOG_SQRT_2PI = math.log(math.sqrt(2 * math.pi))


def gaussian_log_prob(mean: Tensor, std: Tensor, actions: Tensor) -> Tensor:
    """`log_prob(Normal(mean, std), actions)` without the distribution object, the same operations
    in the same order, so bit for bit the same value (tests/test_algos.py checks it); acting calls
    it once per decision, where building a Normal (argument checks included) cost more than the
    policy's MLP."""
    return (-((actions - mean) ** 2) / (2 * std**2) - std.log() - LOG_SQRT_2PI).sum(dim=-1)


def gaussian_log_prob_numpy(
    mean: np.ndarray, std: np.ndarray, log_of_std: np.ndarray, actions: np.ndarray
) -> np.ndarray:
    """`gaussian_log_prob` in numpy, for acting, where a numpy call on a few numbers costs less than
    a torch one: the same float32 operations in the same order, each exactly rounded in both, so the
    same bits; log(std) comes from torch (a log is not exactly rounded, so it must be torch's)."""
    return (-((actions - mean) ** 2) / (2 * std**2) - log_of_std - LOG_SQRT_2PI).sum(axis=-1)


def entropy(dist: Normal) -> Tensor:
    return dist.entropy().sum(dim=-1)


class Critic(nn.Module):
    """State-value MLP. out_dim=1 returns [N]; out_dim=F returns [N, F] (e.g. successor features).

    normalized=True: the MLP predicts targets in units of their running mean and std (buffers, one
    per output), and forward returns them in return units. `fit_target_scale` moves the statistics
    towards a batch's returns and rescales the last layer so that every prediction stays what it
    was (Pop-Art's output preservation, van Hasselt et al. 2016): the old values an update clips
    against and the advantages already computed remain valid.
    """

    # The std's floor, in return units: a target that never varies (a feature that stays 0) would
    # otherwise divide its loss by ~0.
    MIN_TARGET_STD = 1e-2
    # Statistics of the first 1/RATE batches are averaged alike; later ones follow the returns'
    # drift with that memory.
    MIN_FIT_RATE = 0.05
    target_mean: Tensor
    target_square: Tensor
    target_std: Tensor
    batches_fitted: Tensor

    def __init__(self, in_dim: int, hidden_sizes: Sequence[int], out_dim: int = 1, normalized: bool = False) -> None:
        super().__init__()
        self.out_dim = out_dim
        self.normalized = normalized
        self.net = mlp(in_dim, hidden_sizes, out_dim, out_gain=1.0)
        if normalized:
            self.register_buffer("target_mean", torch.zeros(out_dim))
            self.register_buffer("target_square", torch.ones(out_dim))  # running E[target^2]
            self.register_buffer("target_std", torch.ones(out_dim))
            self.register_buffer("batches_fitted", torch.zeros((), dtype=torch.long))

    def forward(self, x: Tensor) -> Tensor:
        v = self.net(x)
        if self.normalized:
            v = v * self.target_std + self.target_mean
        return v.squeeze(-1) if self.out_dim == 1 else v

    @torch.no_grad()
    def fit_target_scale(self, returns: Tensor) -> None:
        """Update the running mean and std with a batch of targets ([N] or [N, F]), outputs preserved."""
        if not self.normalized or returns.numel() == 0:
            return
        targets = returns.reshape(-1, self.out_dim).to(self.target_mean.dtype)
        self.batches_fitted += 1
        rate = max(1.0 / int(self.batches_fitted), self.MIN_FIT_RATE)
        old_mean, old_std = self.target_mean.clone(), self.target_std.clone()
        self.target_mean.lerp_(targets.mean(0), rate)
        self.target_square.lerp_((targets**2).mean(0), rate)
        variance = (self.target_square - self.target_mean**2).clamp(min=self.MIN_TARGET_STD**2)
        self.target_std.copy_(variance.sqrt())
        last = self.net[-1]
        assert isinstance(last, nn.Linear)
        last.weight.mul_((old_std / self.target_std).unsqueeze(1))
        last.bias.copy_((old_std * last.bias + old_mean - self.target_mean) / self.target_std)

    def target_scale(self) -> Tensor | None:
        """The std that divides this critic's errors in its loss (None: losses in return units)."""
        return self.target_std if self.normalized else None
