"""PPO's pure functions: GAE, the clipped losses, the KL estimate, minibatches (algos/ppo.py's epochs)."""

from __future__ import annotations

from collections.abc import Iterator

import torch
from torch import Tensor


def gae(rewards: Tensor, values: Tensor, done: Tensor, gamma: float, lam: float) -> tuple[Tensor, Tensor]:
    """Generalised advantage estimation over complete trajectories laid out flat.

    rewards, values: [N] or [N, F] (per-feature GAE for successor features); done: [N], 1 on the
    last row of each trajectory, which is treated as terminal (no bootstrap after it).
    Returns (advantages, returns = advantages + values), both shaped like rewards.
    """
    if rewards.shape != values.shape or rewards.shape[0] != done.shape[0]:
        raise ValueError(
            f"gae: shapes differ: rewards {tuple(rewards.shape)}, values "
            f"{tuple(values.shape)}, done {tuple(done.shape)}"
        )
    n = rewards.shape[0]
    if n == 0:
        return torch.zeros_like(rewards), torch.zeros_like(values)
    ends = done > 0.5
    ends[-1] = True  # no bootstrap value exists past the batch, so its last row always closes a trajectory

    # Lay the batch out as a [T_max + 1, K, ...] grid (time x trajectory) so the backward recursion
    # runs once per time step for all trajectories at once, instead of once per row. The extra
    # zero row is V(s_T) = 0 after each terminal step; padding cells have r = V = 0, so delta = 0.
    traj = torch.cumsum(ends.long(), 0) - ends.long()
    lengths = torch.bincount(traj)
    starts = torch.cumsum(lengths, 0) - lengths
    t = torch.arange(n, device=rewards.device) - starts[traj]
    grid = (int(lengths.max()) + 1, lengths.numel()) + tuple(rewards.shape[1:])
    r = rewards.new_zeros(grid)
    v = values.new_zeros(grid)
    r[t, traj] = rewards
    v[t, traj] = values

    delta = r[:-1] + gamma * v[1:] - v[:-1]
    adv = torch.zeros_like(delta)
    running = torch.zeros_like(delta[0])
    for step in range(delta.shape[0] - 1, -1, -1):
        running = delta[step] + gamma * lam * running
        adv[step] = running
    advantages = adv[t, traj]
    return advantages, advantages + values


def normalize(x: Tensor, eps: float = 1e-8) -> Tensor:
    """Zero mean, unit std (differentiable: used inside SFDPO's inner step too)."""
    if x.numel() < 2:
        return x - x.mean()
    return (x - x.mean()) / (x.std() + eps)


def clipped_surrogate(logp: Tensor, logp_old: Tensor, advantages: Tensor, clip: float) -> Tensor:
    """PPO's clipped surrogate as a loss to minimise (paper eqs. 2 and 3, first term)."""
    ratio = torch.exp(logp - logp_old)
    surrogate = torch.min(ratio * advantages, ratio.clamp(1.0 - clip, 1.0 + clip) * advantages)
    return -surrogate.mean()


def clipped_value_loss(v: Tensor, v_old: Tensor, target: Tensor, clip: float) -> Tensor:
    """Squared error, pessimistic over the value clipped to v_old +- clip (clip 0: plain MSE)."""
    loss = (v - target) ** 2
    if clip > 0:
        v_clipped = v_old + (v - v_old).clamp(-clip, clip)
        loss = torch.max(loss, (v_clipped - target) ** 2)
    return loss.mean()


def approx_kl(logp: Tensor, logp_old: Tensor) -> Tensor:
    """Low-variance KL(old || new) estimator (Schulman's k3), as CleanRL reports it."""
    log_ratio = logp - logp_old
    return (torch.exp(log_ratio) - 1.0 - log_ratio).mean()


def minibatch_indices(n: int, size: int, generator: torch.Generator) -> Iterator[Tensor]:
    """A random permutation of range(n) cut into minibatches of `size` (the last may be shorter)."""
    perm = torch.randperm(n, generator=generator, device=generator.device)
    yield from perm.split(size)
