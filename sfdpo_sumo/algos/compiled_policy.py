"""A rollout's sampled actions in one compiled call: the Gaussian policy's MLP, the sample and its
log-prob (numba), on a float32 copy of the policy's weights.

A rollout worker acts once per decision for a handful of agents, right after SUMO's steps have
evicted torch from the caches: there the dozen torch calls of `Algorithm.act` (three linear layers,
two tanh, the std, the conversions) cost about 200 us per decision, several times their arithmetic
(`experiments/probes/sampling.py worker` times them in place). The weights stay as they are while a
rollout plays, so a rollout worker takes one `CompiledSampler` per task (`run_task`).

The same float32 operations, not torch's kernels: a layer's sums run in another order than MKL's
and tanh is libm's, so means and samples differ from `act`'s in their last bits (tests/test_algos.py
bounds the difference), and so do the episodes that follow from them. The noise comes from a numpy
generator seeded from the algorithm's (torch.randn cost 29 us a call there, as much as the MLP), so
a run is as reproducible from its seed as before, with other draws. Mean actions (evaluation,
validation) stay on `act`, so evaluations repeat bit for bit.
"""

from __future__ import annotations

import numpy as np
import torch
from numba import njit
from torch import nn

from sfdpo_sumo.algos.models import LOG_SQRT_2PI, GaussianPolicy


class CompiledSampler:
    """Samples actions [A, 2] and their log-probs [A] from a snapshot of `policy`, the noise drawn
    from `rng`."""

    def __init__(self, policy: GaussianPolicy, rng: np.random.Generator) -> None:
        layers = list(policy.mean)
        linear = [m for m in layers[0::2] if isinstance(m, nn.Linear)]
        if len(linear) != len(layers[0::2]) or not all(type(m) is nn.Tanh for m in layers[1::2]):
            raise ValueError("CompiledSampler needs the tanh MLP of models.mlp: Linear, Tanh, ..., Linear")
        with torch.no_grad():
            # Each layer's weight transposed ([in, out], so the inner loop runs along a row), then its bias.
            self.params = torch.cat([torch.cat([m.weight.T.reshape(-1), m.bias]) for m in linear]).float().numpy()
            std = policy.log_std.exp()  # as act computes the std and its log
            self.std, self.log_of_std = std.numpy().copy(), std.log().numpy().copy()
        self.sizes = np.array([linear[0].in_features] + [m.out_features for m in linear], dtype=np.int64)
        self.action_dim = int(self.sizes[-1])
        self.rng = rng

    def __call__(self, obs: np.ndarray, acting_context: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """obs [A, obs_dim] and acting_context [A, rest] (Algorithm.acting_context): the policy's input."""
        n = len(obs)
        if obs.shape[1] + acting_context.shape[1] != self.sizes[0] or len(acting_context) != n:
            raise ValueError(
                f"sample: obs and acting_context must make [A, {self.sizes[0]}], got "
                f"{tuple(obs.shape)} and {tuple(acting_context.shape)}"
            )
        noise = self.rng.standard_normal((n, self.action_dim), dtype=np.float32)
        actions = np.empty((n, self.action_dim), np.float32)
        logp = np.empty(n, np.float32)
        _sample(
            obs if obs.dtype == np.float32 else obs.astype(np.float32),
            acting_context if acting_context.dtype == np.float32 else acting_context.astype(np.float32),
            self.params,
            self.sizes,
            self.std,
            self.log_of_std,
            noise,
            actions,
            logp,
        )
        return actions, logp


@njit(cache=True)
def _sample(obs, extra, params, sizes, std, log_of_std, noise, actions, logp):  # pragma: no cover - compiled
    """Per agent: the MLP on [obs, extra], then mean + std * noise and the Gaussian's log-prob, in
    float32 throughout (the constants too: a float64 one would promote the arithmetic)."""
    width = sizes.max()
    x = np.empty(width, np.float32)
    y = np.empty(width, np.float32)
    n_obs, n_layers = obs.shape[1], len(sizes) - 1
    two, log_sqrt_2pi = np.float32(2.0), np.float32(LOG_SQRT_2PI)
    for agent in range(obs.shape[0]):
        for k in range(n_obs):
            x[k] = obs[agent, k]
        for k in range(extra.shape[1]):
            x[n_obs + k] = extra[agent, k]
        offset = 0
        for layer in range(n_layers):
            n_in, n_out = sizes[layer], sizes[layer + 1]
            weight = params[offset : offset + n_in * n_out].reshape(n_in, n_out)
            bias = params[offset + n_in * n_out : offset + n_in * n_out + n_out]
            offset += n_in * n_out + n_out
            for j in range(n_out):
                y[j] = np.float32(0.0)
            for k in range(n_in):  # outputs side by side: the loop the compiler vectorises
                xk = x[k]
                for j in range(n_out):
                    y[j] += xk * weight[k, j]
            last = layer == n_layers - 1
            for j in range(n_out):
                x[j] = y[j] + bias[j] if last else np.tanh(y[j] + bias[j])
        total = np.float32(0.0)
        for d in range(actions.shape[1]):
            action = x[d] + std[d] * noise[agent, d]
            actions[agent, d] = action
            deviation = action - x[d]
            total += -(deviation * deviation) / (two * (std[d] * std[d])) - log_of_std[d] - log_sqrt_2pi
        logp[agent] = total
