"""CoPO's LCF meta-gradient (sfdpo_sumo/algos/copo.py) on synthetic one-step problems whose best LCF is known."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from torch.func import functional_call

from sfdpo_sumo.algos import RolloutBatch, make_algorithm
from sfdpo_sumo.algos.copo import CoPO
from sfdpo_sumo.algos.models import log_prob
from sfdpo_sumo.algos.ppo_losses import clipped_surrogate

# Small nets; lcf_lr 2x the default so that a few updates move the LCF by degrees, not tenths.
BANDIT = dict(hidden_sizes=(32, 32), epochs=2, minibatch_size=512, lcf_lr=2e-3)
N_STEPS = 512  # env steps per batch, 4 agents each: 2048 rows, 4 LCF minibatches x 5 passes per update


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def bandit_batch(algo: CoPO, rng: np.random.Generator, harm: float, windfall: float = 5.0) -> RolloutBatch:
    """One-step episodes of 4 agents in two neighbour pairs (0, 1) and (2, 3), drawn from algo's policy.

    Agent i's action x (its first action entry) costs itself x^2 / 2, gives its partner +x and takes
    harm * x / 2 from each agent of the other pair. A policy that maximises cos(phi) A_ind + sin(phi) A_nei
    plays x = tan(phi); the global reward per agent is -x^2/2 + (1 - harm) x, best at x = 1 - harm, so the
    best LCF is +45 degrees for harm 0 and -45 degrees for harm 2. A zero-sum windfall (one pair's gain is
    the other's loss) adds noise to the individual and neighbour rewards that the global reward does not
    see, as other agents' fortunes do in traffic: it makes the neighbour advantage mostly unrelated to the
    agent's own action, which is what leaves a product of batch means without a sign.
    """
    n = 4 * N_STEPS
    obs = np.stack([rng.normal(size=n), np.ones(n)], axis=1).astype(np.float32)  # [state, persona weight]
    context = algo.sample_context(n, rng)  # each agent is its own episode: its own phi
    actions, logp = algo.act(obs, context)
    x = actions[:, 0].reshape(N_STEPS, 4)
    partner = x[:, [1, 0, 3, 2]]
    other_pair = np.repeat(np.stack([x[:, 2:].mean(axis=1), x[:, :2].mean(axis=1)], axis=1), 2, axis=1)
    luck = windfall * rng.normal(size=(N_STEPS, 1)) * np.array([1.0, 1.0, -1.0, -1.0])
    reward = (-0.5 * x**2 + partner - harm * other_pair + luck).reshape(n, 1).astype(np.float32)
    rows = np.arange(n)
    t = torch.as_tensor
    return RolloutBatch(
        obs=t(obs),
        context=t(context),
        actions=t(actions),
        logp=t(logp),
        features=t(reward),
        persona_w=torch.ones(n, 1),
        free_flow=t(reward),
        traj_id=t(rows),
        step_id=t(rows // 4),
        done=torch.ones(n),
        neighbours=t(rows[:, None] ^ 1),
        group=t(np.stack([rows, rows ^ 1], axis=1)),
    )


def train_lcf(harm: float, start_deg: float, n_updates: int = 8, seed: int = 0) -> list[float]:
    """lcf_mean (degrees) after each of n_updates CoPO updates, each on a fresh batch of the current policy."""
    algo = make_algorithm("copo", 2, 1, 1, seed=seed, **BANDIT)
    with torch.no_grad():
        algo.lcf.params[0] = math.atanh(start_deg / 90.0)
    rng = np.random.default_rng(seed)
    return [algo.update(bandit_batch(algo, rng, harm))["lcf_mean"] for _ in range(n_updates)]


@pytest.mark.parametrize(
    "harm, best_deg, start_deg", [(0.0, 45.0, 0.0), (0.0, 45.0, -20.0), (2.0, -45.0, 0.0), (2.0, -45.0, 20.0)]
)
def test_lcf_moves_towards_the_best_lcf(harm: float, best_deg: float, start_deg: float) -> None:
    # 8 updates of 20 LCF steps; at Adam's full speed (lcf_lr per step) that is 29 degrees. The per-sample
    # estimator moved 24-32 degrees towards the best in every case (seeds 0-4); the product of means that
    # it replaced moved at most 6, in 4 of the 20 runs the wrong way.
    trajectory = train_lcf(harm, start_deg)
    towards = math.copysign(1.0, best_deg - start_deg)
    assert towards * (trajectory[-1] - start_deg) > 10.0, trajectory


def test_global_alignment_is_the_per_sample_dot_product() -> None:
    # c_i from the jvp equals grad_theta' J_global(theta') . grad_theta log pi_old(a_i|s_i) row by row.
    algo = make_algorithm("copo", 2, 1, 1, seed=0, **BANDIT)
    batch = bandit_batch(algo, np.random.default_rng(0), harm=0.0)
    x, actions = algo.policy_input(batch.obs, batch.context)[:16], batch.actions[:16]
    old = {name: p.detach().clone() for name, p in algo.policy.named_parameters()}
    noise = torch.Generator().manual_seed(1)
    with torch.no_grad():  # a "new" policy away from the old one
        for p in algo.policy.parameters():
            p.add_(0.05 * torch.randn(p.shape, generator=noise))
    adv = torch.linspace(-1.0, 1.0, 16)
    c = algo.global_alignment(x, actions, batch.logp[:16], adv, old)

    new_params = list(algo.policy.parameters())
    ascent = torch.autograd.grad(
        -clipped_surrogate(log_prob(algo.policy(x), actions), batch.logp[:16], adv, algo.config.clip), new_params
    )
    expected = []
    for i in range(16):
        params = {name: p.clone().requires_grad_(True) for name, p in old.items()}
        logp_i = log_prob(functional_call(algo.policy, params, (x[i : i + 1],)), actions[i : i + 1]).sum()
        grads = torch.autograd.grad(logp_i, list(params.values()))
        expected.append(sum((a * g).sum() for a, g in zip(ascent, grads)))
    torch.testing.assert_close(c, torch.stack(expected), rtol=1e-4, atol=1e-6)


def test_lcf_stats_are_logged() -> None:
    algo = make_algorithm("copo", 2, 1, 1, seed=0, **BANDIT)
    stats = algo.update(bandit_batch(algo, np.random.default_rng(0), harm=0.0))
    assert {"lcf_mean", "lcf_std", "lcf_grad_dot", "lcf_meta_grad_norm", "lcf_loss"} <= set(stats)
    assert stats["lcf_meta_grad_norm"] > 0 and stats["lcf_grad_dot"] > 0  # harm 0: more neighbour weight helps
