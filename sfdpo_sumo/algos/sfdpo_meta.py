"""SFDPO's meta level, the parts that need no SFDPO: the look-ahead loss through one inner policy
step, the pairs of disjoint minibatches it is taken on, and the log of Omega's gradients."""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial

import torch
from torch import Tensor, nn
from torch.func import functional_call

from sfdpo_sumo.algos.models import log_prob
from sfdpo_sumo.algos.ppo_losses import clipped_surrogate, minibatch_indices

GRADIENT_KEYS = (
    "meta_loss",
    "prefer_loss",
    "meta_grad_norm",
    "prefer_grad_norm",
    "meta_prefer_cosine",
    "meta_grad_agreement",
    "prefer_grad_agreement",
    "meta_grad_agreement_batches",
    "prefer_grad_agreement_batches",
)


def look_ahead_loss(
    policy: nn.Module,
    clip: float,
    inner_lr: float,
    inner: tuple[Tensor, Tensor, Tensor, Tensor],
    outer: tuple[Tensor, Tensor, Tensor, Tensor],
) -> Tensor:
    """Outer PPO loss at theta' = theta - inner_lr grad_theta L^P(theta).

    inner, outer: (policy input, actions, behaviour log-probs, advantages) of two sets of rows;
    differentiable in both advantages.
    """
    # Only the trained parameters move (the log-std may be set by a schedule instead).
    params: dict[str, Tensor] = {k: v for k, v in policy.named_parameters() if v.requires_grad}

    def policy_logp(p: dict[str, Tensor], x: Tensor, actions: Tensor) -> Tensor:
        return log_prob(functional_call(policy, p, (x,)), actions)

    x, actions, logp_old, adv = inner
    loss = clipped_surrogate(policy_logp(params, x, actions), logp_old, adv, clip)
    grads = torch.autograd.grad(loss, list(params.values()), create_graph=True)
    fast = {k: v - inner_lr * g for (k, v), g in zip(params.items(), grads)}
    x, actions, logp_old, adv = outer
    return clipped_surrogate(policy_logp(fast, x, actions), logp_old, adv, clip)


def meta_minibatches(n: int, minibatch_size: int, generator: torch.Generator) -> list[tuple[Tensor, Tensor]]:
    """Pairs (outer rows, inner rows) of disjoint minibatches covering the batch once as outer.

    Disjoint: on the same rows the inner step fits those rows' advantages, and the look-ahead
    then rewards any w whose A^S correlates with its A^P on them, even where w changes no
    behaviour; on other rows only what the inner step learned in general counts.
    """
    size = min(minibatch_size, max(1, -(-n // 2)))  # at least two minibatches
    chunks = list(minibatch_indices(n, size, generator))
    return [(chunks[k], chunks[(k + 1) % len(chunks)]) for k in range(len(chunks))]


class GradientLog:
    """The two parts of Omega's gradient over one update: their norms as they enter each step
    (lambda_prefer included), their cosine, and whether each points the same way from one minibatch
    to the next and from one batch to the next (a gradient that holds its direction moves Omega,
    one whose direction is noise averages out under Adam however large its norm).

    last_batch: each part's summed gradient of the previous update, updated in place by stats()."""

    def __init__(self, params: Sequence[Tensor], last_batch: dict[str, Tensor]) -> None:
        self.totals = dict.fromkeys(GRADIENT_KEYS, 0.0)
        self.last_batch = last_batch
        self.previous: dict[str, Tensor] = {}
        self.summed = {part: params[0].new_zeros(sum(p.numel() for p in params)) for part in ("meta", "prefer")}
        self.steps = 0
        self.cosine = partial(nn.functional.cosine_similarity, dim=0, eps=1e-12)

    def record(self, g_meta: list[Tensor], g_prefer: list[Tensor]) -> None:
        flat_meta = torch.cat([g.flatten() for g in g_meta])
        flat_prefer = torch.cat([g.flatten() for g in g_prefer])
        self.totals["meta_grad_norm"] += flat_meta.norm().item()
        self.totals["prefer_grad_norm"] += flat_prefer.norm().item()
        self.totals["meta_prefer_cosine"] += self.cosine(flat_meta, flat_prefer).item()
        for part, flat in (("meta", flat_meta), ("prefer", flat_prefer)):
            if part in self.previous:  # the first step has none: its share is left to the others
                self.totals[f"{part}_grad_agreement"] += self.cosine(flat, self.previous[part]).item()
            self.previous[part] = flat
            self.summed[part] += flat
        self.steps += 1

    def stats(self) -> dict[str, float]:
        """The update's means (all 0 without a step)."""
        if not self.steps:
            return dict(self.totals)
        stats = {k: v / self.steps for k, v in self.totals.items()}
        for part in ("meta", "prefer"):
            stats[f"{part}_grad_agreement"] = self.totals[f"{part}_grad_agreement"] / max(self.steps - 1, 1)
            last = self.last_batch.get(part)
            stats[f"{part}_grad_agreement_batches"] = (
                self.cosine(self.summed[part], last).item() if last is not None else 0.0
            )
            self.last_batch[part] = self.summed[part]
        return stats
