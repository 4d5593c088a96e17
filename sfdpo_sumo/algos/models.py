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
    """State-value MLP. out_dim=1 returns [N]; out_dim=F returns [N, F] (e.g. successor features)."""

    def __init__(self, in_dim: int, hidden_sizes: Sequence[int], out_dim: int = 1) -> None:
        super().__init__()
        self.out_dim = out_dim
        self.net = mlp(in_dim, hidden_sizes, out_dim, out_gain=1.0)

    def forward(self, x: Tensor) -> Tensor:
        v = self.net(x)
        return v.squeeze(-1) if self.out_dim == 1 else v
