"""SFDPO's preference model, meta level, budget and crash costs, on hand-built batches (no SUMO).

The batches are one-step episodes of agents met in pairs or triples at a step, so each test controls
exactly what the drawn weights w do: here the outcome is computed from w itself (as if the policy had
already learned to act on it), which isolates how Omega learns from what its weights lead to.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
import torch

from sfdpo_sumo.algos import RolloutBatch, make_algorithm
from sfdpo_sumo.algos.sfdpo import SFDPO
from sfdpo_sumo.algos.sfdpo_preferences import COLLISION_SAFETY, crash_cost, socialised_reward

OBS_DIM, F, M = 10, 6, 4
PROGRESS, SAFETY, COURTESY, HARMONY = 0, 2, 4, 5
# The synthetic actions are generic, not a lane intent: both dimensions explore alike (std 0.6).
SMALL = dict(hidden_sizes=(16, 16), epochs=2, minibatch_size=128, lane_init_log_std=-0.5)


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def group_batch(
    algo: SFDPO,
    persona: np.ndarray,
    persona_w: np.ndarray,
    group_size: int,
    outcome: Callable[[np.ndarray, np.random.Generator], np.ndarray] | None,
    rng: np.random.Generator,
) -> RolloutBatch:
    """One-step episodes; rows k*group_size .. (k+1)*group_size - 1 meet at step k and form a group.

    persona [N, F] in [0, 1] ends the observation; outcome(w, rng) gives the features from the
    weights each agent drew (w [N, F] from Omega and the agent's context, as the policy saw them);
    None: the features are noise, unrelated to the weights and to the actions.
    """
    n = len(persona)
    rows = np.arange(n)
    step = rows // group_size
    obs = rng.normal(size=(n, OBS_DIM)).astype(np.float32)
    obs[:, -F:] = persona
    context = algo.sample_context(n, rng)
    actions, logp = algo.act(obs, context)
    t = torch.as_tensor
    if outcome is None:
        features = rng.normal(size=(n, F)).astype(np.float32)
    else:
        with torch.no_grad():
            w = algo.omega.weights(algo.omega.sample(t(persona), t(context)), t(persona_w)).numpy()
        features = outcome(w, rng).astype(np.float32)
    free_flow = features.copy()
    free_flow[:, PROGRESS] = features[:, PROGRESS].max() + 0.1  # an ideal above what anyone got
    members = step[:, None] * group_size + np.arange(group_size)[None, :]
    neighbours = np.stack([m[m != r] for r, m in zip(rows, members)])
    return RolloutBatch(
        obs=t(obs),
        context=t(context),
        actions=t(actions),
        logp=t(logp),
        features=t(features),
        persona_w=t(persona_w),
        free_flow=t(free_flow),
        traj_id=t(rows),
        step_id=t(step),
        done=torch.ones(n),
        neighbours=t(neighbours),
        group=t(members),
    )


# --- (a) Omega learns the fair weight ------------------------------------------------------------

YIELDER = np.array([0.1, 0.1, 0.1, 0.1, 0.9, 0.1], dtype=np.float32)  # personas as Omega sees them
OTHER = np.array([0.1, 0.1, 0.1, 0.1, 0.2, 0.1], dtype=np.float32)
FAIR_COURTESY = 0.3


def yielding_outcome(w: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Pairs (yielder, other): the more courtesy the yielder drives with, the more progress it gives
    up (1 - c) and the more the other makes (c + 0.4). Both value progress only, so the worst-off
    member does best at c = 0.3, where the two meet: the fair weight, neither 0 nor 1."""
    c = w[0::2, COURTESY]
    features = np.zeros((len(w), F))
    features[0::2, PROGRESS] = 1.0 - c
    features[1::2, PROGRESS] = c + 0.4
    features[:, PROGRESS] += 0.05 * rng.normal(size=len(w))
    return features


def yielder_courtesy(algo: SFDPO) -> float:
    with torch.no_grad():
        w = algo.omega.weights(algo.omega.mean(torch.as_tensor(YIELDER)[None]), torch.zeros(1, F))
    return w[0, COURTESY].item()


@pytest.mark.parametrize("start", [0.1, 0.7])
def test_omega_learns_the_fair_courtesy_weight(start):
    # A high omega_lr so that 60 updates suffice; everything else is the default method.
    algo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, omega_lr=0.01, **SMALL)
    with torch.no_grad():  # start Omega's mean courtesy weight at `start` (its last layer is ~0)
        algo.omega.net[-1].bias[COURTESY - M] = math.log(start / (1.0 - start))
    assert yielder_courtesy(algo) == pytest.approx(start, abs=0.02)
    persona = np.tile(np.stack([YIELDER, OTHER]), (256, 1))
    persona_w = np.zeros_like(persona)
    persona_w[:, PROGRESS] = 1.0
    rng = np.random.default_rng(0)
    for _ in range(60):
        algo.update(group_batch(algo, persona, persona_w, 2, yielding_outcome, rng))
    final = yielder_courtesy(algo)
    assert abs(final - FAIR_COURTESY) < 0.06, (start, final)


# --- (b) no drift where w changes nothing --------------------------------------------------------


def test_omega_does_not_drift_where_weights_change_nothing():
    """Features are noise, whatever w and the actions: nothing for Omega to learn, so its weights must
    stay put. The earlier preference term (raise min_j w . A^B_j through w) fails this: the group's
    worst-off member tends to have negative A^B, so it pushed every subjective weight down (here
    courtesy 0.50 -> 0.24 and harmony 0.50 -> 0.23 over these 60 updates with its defaults)."""
    algo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, **SMALL)  # default omega_lr
    rng = np.random.default_rng(10)
    first = None
    for _ in range(60):
        persona = rng.uniform(0.2, 1.0, size=(384, F)).astype(np.float32)
        stats = algo.update(group_batch(algo, persona, 2.0 * persona, 3, None, rng))
        first = first or stats
    for name in ("courtesy", "harmony"):
        assert abs(stats[f"pref_w_{name}"] - first[f"pref_w_{name}"]) < 0.03, (name, first, stats)


# --- (c) a crash's cost stays with the collider ---------------------------------------------------


def test_socialised_reward_keeps_a_crash_with_its_collider():
    # One step, one group of three; row 0 crashed (terminal, safety -5), rows 1 and 2 drive on.
    w = torch.tensor([[1.0, 2.0], [1.0, 2.0], [1.0, 4.0]])  # features: progress, safety
    features = torch.tensor([[0.2, -5.0], [0.5, -0.1], [0.8, 0.0]])
    free_flow = torch.tensor([[1.0, 0.0]] * 3)
    done = torch.tensor([1.0, 0.0, 0.0])
    group = torch.tensor([[0, 1, 2], [1, 0, 2], [2, 0, 1]])
    kept = crash_cost(w, features, done, safety=1)
    torch.testing.assert_close(kept, torch.tensor([-10.0, 0.0, 0.0]))  # safety weight 2 x -5

    # Shortfalls without the crash: 1 - 0.2 = 0.8, 1 - (0.5 - 0.2) = 0.7, 1 - 0.8 = 0.2.
    torch.testing.assert_close(
        socialised_reward(w, features, free_flow, group, kept),
        torch.tensor([1.0 - 1.7 / 3 - 10.0, 1.0 - 1.7 / 3, 1.0 - 1.7 / 3]),
    )
    # Shared (the ablation): the collider's shortfall of 10.8 joins the pool, each pays a third of it.
    torch.testing.assert_close(
        socialised_reward(w, features, free_flow, group), torch.tensor([1.0 - (10.8 + 0.7 + 0.2) / 3] * 3)
    )
    # Summed over the group, r^S is the same either way: the crash is moved, not forgiven.
    assert socialised_reward(w, features, free_flow, group, kept).sum() == pytest.approx(
        socialised_reward(w, features, free_flow, group).sum().item()
    )
    # A terminal row without a crash (arrival, timeout) and a TTC cost are not crashes.
    assert (
        crash_cost(w, torch.tensor([[1.0, 0.0], [0.0, -0.1], [0.0, COLLISION_SAFETY + 0.1]]), torch.ones(3), safety=1)
        .abs()
        .sum()
        == 0
    )


def test_crash_threshold_matches_the_env_features():
    from sfdpo_sumo.env.features import COLLISION_PENALTY, TTC_RATE
    from sfdpo_sumo.scenario.settings import Settings

    # Between a crash's safety feature and the largest TTC cost of a step driven on.
    assert -COLLISION_PENALTY < COLLISION_SAFETY < -TTC_RATE * Settings().decision_interval


# --- (d) the meta-gradient is a real part of Omega's step -----------------------------------------


def test_meta_gradient_is_comparable_to_the_preference_term():
    algo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, **SMALL)
    persona = np.tile(np.stack([YIELDER, OTHER]), (256, 1))
    persona_w = np.zeros_like(persona)
    persona_w[:, PROGRESS] = 1.0
    stats = algo.update(group_batch(algo, persona, persona_w, 2, yielding_outcome, np.random.default_rng(0)))
    ratio = stats["meta_grad_norm"] / stats["prefer_grad_norm"]
    print(
        f"meta_grad_norm {stats['meta_grad_norm']:.2e}, prefer_grad_norm {stats['prefer_grad_norm']:.2e}, "
        f"ratio {ratio:.2f}, cosine {stats['meta_prefer_cosine']:+.2f}"
    )
    assert stats["meta_grad_norm"] > 0
    assert 0.2 < ratio < 5.0


def test_outer_advantage_fixed_leaves_omega_only_the_inner_step():
    """With the inner step blind to the subjective weights (their A^B zeroed), Omega's subjective
    outputs get a meta-gradient only through a differentiable A^S in the outer loss
    (outer_advantage="differentiable": reshaping the yardstick, no behaviour); with the default
    "fixed" A^S, and without a socialised reward (social=False), that path is gone."""
    persona = np.random.default_rng(1).uniform(0.2, 1.0, size=(256, F)).astype(np.float32)
    gradients = {}
    for name, options in (
        ("differentiable", {"outer_advantage": "differentiable"}),
        ("fixed", {}),
        ("no social", {"social": False}),
    ):
        algo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, lambda_prefer=0.0, **options, **SMALL)
        batch = algo.check_batch(group_batch(algo, persona, 2.0 * persona, 2, None, np.random.default_rng(2)))
        prep = algo.prepare(batch)
        prep.adv_b[:, M:] = 0.0
        rows = torch.arange(len(batch))
        loss = algo.meta_loss(batch, prep, rows[::2], rows[1::2])
        gradients[name] = torch.autograd.grad(loss, algo.omega.net[-1].bias)[0]
    assert gradients["differentiable"].abs().min() > 0
    assert gradients["fixed"].abs().max() == 0
    assert gradients["no social"].abs().max() == 0


# --- budget, acting, evaluation --------------------------------------------------------------------


def count_policy_steps(algo, batch: RolloutBatch) -> int:
    steps = 0
    step = algo.optimizer.step

    def counting_step(*args, **kwargs):
        nonlocal steps
        steps += 1
        return step(*args, **kwargs)

    algo.optimizer.step = counting_step
    algo.update(batch)
    return steps


@pytest.mark.parametrize("epochs", [2, 5])
def test_same_policy_update_budget_as_ippo(epochs):
    config = dict(SMALL, epochs=epochs)
    sfdpo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, **config)
    persona = np.tile(YIELDER, (300, 1))
    batch = group_batch(sfdpo, persona, persona, 3, None, np.random.default_rng(0))
    ippo = make_algorithm("ippo", OBS_DIM, F, M, seed=0, **config)
    ippo_batch = RolloutBatch(**{**batch.__dict__, "context": torch.zeros(len(batch), 0)})
    expected = epochs * math.ceil(len(batch) / SMALL["minibatch_size"])
    assert count_policy_steps(ippo, ippo_batch) == expected
    assert count_policy_steps(sfdpo, batch) == expected
    with pytest.raises(ValueError, match="epochs"):  # one pass cannot be split between L^P and L^S
        make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, epochs=1)


def test_weights_are_drawn_per_agent_and_evaluation_uses_the_mean():
    algo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, **SMALL)
    context = algo.sample_context(2000, np.random.default_rng(0))
    assert context.shape == (2000, 2) and context.dtype == np.float32  # courtesy, harmony
    obs = np.tile(np.random.default_rng(1).normal(size=(1, OBS_DIM)).astype(np.float32), (2000, 1))
    x = algo.policy_input(torch.as_tensor(obs), torch.as_tensor(context))
    courtesy = x[:, OBS_DIM].numpy()
    assert 0.08 < courtesy.std() < 0.15  # sigmoid of N(0, 0.5): about 0.12
    # Mean actions go with Omega's mean weights: the context's noise is ignored.
    mean_action, _ = algo.act(obs[:3], context[:3], deterministic=True)
    np.testing.assert_array_equal(mean_action, algo.act(obs[:3], np.zeros_like(context[:3]), deterministic=True)[0])


def test_gradient_agreement_between_minibatches_and_batches_is_reported():
    """Cosines in [-1, 1]; the first update has no batch before it (0); on a problem whose fair
    weights are fixed, the preference gradient keeps its direction from batch to batch."""
    algo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, **SMALL)
    persona = np.tile(np.stack([YIELDER, OTHER]), (256, 1))
    persona_w = np.zeros_like(persona)
    persona_w[:, PROGRESS] = 1.0
    rng = np.random.default_rng(0)
    stats = [algo.update(group_batch(algo, persona, persona_w, 2, yielding_outcome, rng)) for _ in range(2)]
    keys = [f"{part}_grad_agreement{which}" for part in ("meta", "prefer") for which in ("", "_batches")]
    assert stats[0]["meta_grad_agreement_batches"] == stats[0]["prefer_grad_agreement_batches"] == 0.0
    assert all(-1.0 <= s[k] <= 1.0 for s in stats for k in keys)
    assert stats[1]["prefer_grad_agreement_batches"] > 0.5
