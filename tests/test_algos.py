"""Unit tests of the learners (sfdpo_sumo/algos): small random tensors, no SUMO."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from sfdpo_sumo.algos import ALGORITHMS, RolloutBatch, make_algorithm
from sfdpo_sumo.algos.batch import gather_mean, step_mean
from sfdpo_sumo.algos.compiled_policy import CompiledSampler
from sfdpo_sumo.algos.models import log_prob
from sfdpo_sumo.algos.ppo import Algorithm
from sfdpo_sumo.algos.ppo_losses import gae
from sfdpo_sumo.algos.sfdpo_preferences import (
    group_min,
    personalised_advantage,
    preference_advantage,
    socialised_reward,
)

OBS_DIM, F, M = 10, 6, 4
SMALL = dict(hidden_sizes=(16, 16), epochs=2, minibatch_size=32)


def make_batch(
    algo: Algorithm, n_episodes: int = 3, n_agents: int = 4, horizon: int = 8, seed: int = 0
) -> RolloutBatch:
    """A valid synthetic batch: agents enter and leave at random steps; neighbours are a random
    subset of the other agents present at the same step; the group is the agent plus its neighbours."""
    rng = np.random.default_rng(seed)
    traj_rows: list[tuple[int, int, int]] = []  # (traj, episode, t) in traj-major order
    traj = 0
    for episode in range(n_episodes):
        for _ in range(n_agents):
            start = int(rng.integers(0, horizon // 2))
            length = int(rng.integers(2, horizon - start + 1))
            traj_rows += [(traj, episode, t) for t in range(start, start + length)]
            traj += 1
    n = len(traj_rows)
    traj_id = np.array([r[0] for r in traj_rows])
    step_id = np.array([r[1] * horizon + r[2] for r in traj_rows])
    done = np.zeros(n, dtype=np.float32)
    done[np.r_[traj_id[1:] != traj_id[:-1], True]] = 1.0

    persona = rng.uniform(0.2, 1.0, size=(traj, F)).astype(np.float32)
    obs = rng.normal(size=(n, OBS_DIM)).astype(np.float32)
    obs[:, -F:] = persona[traj_id]
    context = algo.sample_context(traj, rng)[traj_id]
    actions, logp = algo.act(obs, context)
    features = rng.normal(size=(n, F)).astype(np.float32)
    free_flow = features + np.abs(rng.normal(size=(n, F))).astype(np.float32)

    k = n_agents - 1
    neighbours = -np.ones((n, k), dtype=np.int64)
    group = -np.ones((n, k + 1), dtype=np.int64)
    for i in range(n):
        others = [j for j in np.flatnonzero(step_id == step_id[i]) if j != i and rng.random() < 0.7]
        neighbours[i, : len(others)] = others
        group[i, 0] = i
        group[i, 1 : 1 + len(others)] = others

    t = torch.as_tensor
    return RolloutBatch(
        obs=t(obs),
        context=t(context),
        actions=t(actions),
        logp=t(logp),
        features=t(features),
        persona_w=t(persona[traj_id] * 2.0),
        free_flow=t(free_flow),
        traj_id=t(traj_id),
        step_id=t(step_id),
        done=t(done),
        neighbours=t(neighbours),
        group=t(group),
    )


# --- GAE ---------------------------------------------------------------------------------------


def test_gae_hand_computed_with_trajectory_boundary():
    # Two trajectories: rows 0-2 and rows 3-4; gamma 0.9, lambda 0.8 (gamma * lambda = 0.72).
    rewards = torch.tensor([1.0, 2.0, 3.0, 4.0, 5.0])
    values = torch.tensor([0.5, 1.0, 1.5, 2.0, 2.5])
    done = torch.tensor([0.0, 0.0, 1.0, 0.0, 1.0])
    # deltas: 1 + .9*1 - .5 = 1.4; 2 + .9*1.5 - 1 = 2.35; 3 - 1.5 = 1.5 (terminal);
    #         4 + .9*2.5 - 2 = 4.25; 5 - 2.5 = 2.5 (terminal; no leak from row 2 into row 3)
    expected = torch.tensor([1.4 + 0.72 * (2.35 + 0.72 * 1.5), 2.35 + 0.72 * 1.5, 1.5, 4.25 + 0.72 * 2.5, 2.5])
    adv, ret = gae(rewards, values, done, gamma=0.9, lam=0.8)
    torch.testing.assert_close(adv, expected)
    torch.testing.assert_close(ret, expected + values)

    # [N, F]: each column is its own GAE; column 0 is the case above.
    rewards_f = torch.stack([rewards, -2 * rewards], dim=1)
    values_f = torch.stack([values, values.flip(0)], dim=1)
    adv_f, ret_f = gae(rewards_f, values_f, done, gamma=0.9, lam=0.8)
    assert adv_f.shape == (5, 2)
    torch.testing.assert_close(adv_f[:, 0], expected)
    torch.testing.assert_close(adv_f[:, 1], gae(rewards_f[:, 1], values_f[:, 1], done, 0.9, 0.8)[0])
    torch.testing.assert_close(ret_f, adv_f + values_f)


# --- SFDPO pieces --------------------------------------------------------------------------------


def test_personalised_advantage_is_linear_in_w():
    g = torch.Generator().manual_seed(1)
    adv_b = torch.randn(7, F, generator=g)
    w1, w2 = torch.rand(7, F, generator=g), torch.rand(7, F, generator=g)
    a, b = 0.7, -1.3
    torch.testing.assert_close(
        personalised_advantage(a * w1 + b * w2, adv_b),
        a * personalised_advantage(w1, adv_b) + b * personalised_advantage(w2, adv_b),
    )


def test_socialised_reward_shares_loss_and_prefer_is_group_min():
    # Rows 0 and 1 form a group; row 2 is alone (its group lists only itself).
    w = torch.ones(3, 1)
    features = torch.tensor([[1.0], [3.0], [2.0]])
    free_flow = torch.tensor([[4.0], [4.0], [5.0]])
    group = torch.tensor([[0, 1], [1, 0], [2, -1]])
    # losses: 3, 1, 3; group mean of 0/1 is 2 -> r^S = 4 - 2 for both; the lone agent keeps r^P = 2.
    torch.testing.assert_close(socialised_reward(w, features, free_flow, group), torch.tensor([2.0, 2.0, 2.0]))
    a_p = torch.tensor([0.5, -1.0, 3.0])
    torch.testing.assert_close(group_min(a_p, group), torch.tensor([-1.0, -1.0, 3.0]))
    # A^prefer: the min of the members' returns minus the min of their values (max-min over outcomes).
    values = torch.tensor([1.0, 0.0, 2.0])
    torch.testing.assert_close(preference_advantage(a_p, values, group), torch.tensor([-1.0, -1.0, 1.0]))


def test_neighbour_and_step_means():
    r = torch.tensor([1.0, 2.0, 4.0, 8.0])
    neighbours = torch.tensor([[1, 2], [0, -1], [-1, -1], [-1, -1]])
    torch.testing.assert_close(gather_mean(r, neighbours, torch.zeros(4)), torch.tensor([3.0, 1.0, 0.0, 0.0]))
    torch.testing.assert_close(step_mean(r, torch.tensor([5, 5, 5, 9])), torch.tensor([7 / 3, 7 / 3, 7 / 3, 8.0]))


def test_sfdpo_meta_gradient_reaches_omega():
    # lambda_prefer = 0: Omega's gradient can only come through the look-ahead step theta'(Omega).
    algo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, lambda_prefer=0.0, **SMALL)
    batch = make_batch(algo)
    prep = algo.prepare(batch)
    rows = torch.arange(len(batch))
    loss = algo.meta_loss(batch, prep, rows[::2], rows[1::2])
    grads = torch.autograd.grad(loss, list(algo.omega.parameters()))
    flat = torch.cat([g.flatten() for g in grads])
    assert torch.isfinite(flat).all()
    assert flat.abs().sum() > 0

    before = [p.detach().clone() for p in algo.omega.parameters()]
    algo.update(batch)
    moved = sum((p.detach() - q).abs().sum().item() for p, q in zip(algo.omega.parameters(), before))
    assert moved > 0


@pytest.mark.parametrize("overrides", [dict(meta=False), dict(social=False), dict(meta=False, social=False)])
def test_sfdpo_ablations_train(overrides):
    algo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, **SMALL, **overrides)
    batch = make_batch(algo)
    policy_before = [p.detach().clone() for p in algo.policy.parameters()]
    omega_before = [p.detach().clone() for p in algo.omega.parameters()]
    stats = algo.update(batch)
    assert all(math.isfinite(v) for v in stats.values())
    assert any(not torch.equal(p, q) for p, q in zip(algo.policy.parameters(), policy_before))
    omega_moved = any(not torch.equal(p, q) for p, q in zip(algo.omega.parameters(), omega_before))
    assert omega_moved == (overrides.get("meta", True) or overrides.get("social", True))
    assert ("loss_s" in stats) == overrides.get("social", True)


# --- CoPO --------------------------------------------------------------------------------------


def test_copo_meta_update_moves_lcf():
    algo = make_algorithm("copo", OBS_DIM, F, M, seed=0, **SMALL)
    batch = make_batch(algo)
    before = algo.lcf.params.detach().clone()
    stats = algo.update(batch)
    assert stats["lcf_grad_dot"] != 0.0
    assert not torch.equal(algo.lcf.params.detach(), before)
    assert math.isfinite(stats["lcf_mean"]) and stats["lcf_std"] > 0


def test_copo_context_is_phi_in_radians():
    algo = make_algorithm("copo", OBS_DIM, F, M, seed=0, **SMALL)
    phi = algo.sample_context(500, np.random.default_rng(0))
    assert phi.shape == (500, 1) and phi.dtype == np.float32
    assert np.all(np.abs(phi) <= math.pi / 2)
    assert abs(phi.std() - 0.1 * math.pi / 2) < 0.03  # initial_lcf_std 0.1 in units of pi/2


# --- all three ---------------------------------------------------------------------------------

EXPECTED_KEYS = {
    "ippo": set(),
    "copo": {"lcf_mean", "lcf_std"},
    "sfdpo": {"loss_p", "loss_s", "meta_loss", "prefer_adv"}
    | {f"pref_w_{n}" for n in ("progress", "comfort", "safety", "goal", "courtesy", "harmony")},
}


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_update_returns_finite_stats(name):
    algo = make_algorithm(name, OBS_DIM, F, M, seed=0, **SMALL)
    stats = algo.update(make_batch(algo))
    assert {"policy_loss", "value_loss", "entropy", "approx_kl"} | EXPECTED_KEYS[name] <= set(stats)
    assert all(isinstance(v, float) and math.isfinite(v) for v in stats.values()), stats


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_act_shapes(name):
    algo = make_algorithm(name, OBS_DIM, F, M, seed=0, **SMALL)
    obs = np.random.default_rng(0).normal(size=(5, OBS_DIM)).astype(np.float32)
    context = algo.sample_context(5, np.random.default_rng(0))
    actions, logp = algo.act(obs, context)
    assert actions.shape == (5, 2) and logp.shape == (5,)
    assert actions.dtype == np.float32 and logp.dtype == np.float32
    mean1, _ = algo.act(obs, context, deterministic=True)
    mean2, _ = algo.act(obs, context, deterministic=True)
    np.testing.assert_array_equal(mean1, mean2)
    assert not np.allclose(actions, mean1)
    with pytest.raises(ValueError):
        algo.act(obs[:, 1:], context)


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
@pytest.mark.parametrize("agents", [7, 40])
def test_act_gives_what_the_policy_distribution_gives_bit_for_bit(name, agents):
    """act() skips torch.distributions for speed (and finishes in numpy); actions and log-probs
    must be exactly those of the Normal the training losses use, drawn from the same generator
    state (what sampling computed before the fast path), with the acting context made by act or
    handed to it (as a rollout does)."""
    algo = make_algorithm(name, OBS_DIM, F, M, seed=0, **SMALL)
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(agents, OBS_DIM)).astype(np.float32)
    context = algo.sample_context(agents, rng)
    x = algo.policy_input(torch.as_tensor(obs), torch.as_tensor(context).reshape(agents, algo.context_dim))
    with torch.no_grad():
        dist = algo.policy(x)
        algo.generator.manual_seed(3)
        expected = dist.mean + dist.stddev * torch.randn(dist.mean.shape, generator=algo.generator)
        expected_logp = log_prob(dist, expected)
    for acting_context in (None, algo.acting_context(obs, context)):
        algo.generator.manual_seed(3)
        actions, logp = algo.act(obs, context, acting_context=acting_context)
        assert torch.equal(torch.from_numpy(actions), expected)
        assert torch.equal(torch.from_numpy(logp), expected_logp)
    mean, mean_logp = algo.act(obs, context, deterministic=name != "sfdpo")  # SFDPO's mean zeroes the context
    if name != "sfdpo":
        assert torch.equal(torch.from_numpy(mean), dist.mean)
        assert torch.equal(torch.from_numpy(mean_logp), log_prob(dist, dist.mean))


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
@pytest.mark.parametrize("hidden_sizes", [(128, 128), (24, 40, 8)])
def test_the_compiled_sampler_gives_the_policy_distribution_within_rounding(name, hidden_sizes):
    """Sampled actions in a rollout come from a compiled copy of the policy (algos/compiled_policy.py):
    the same float32 operations in another order than torch's kernels, so equal to the Normal the
    losses use to within float32 rounding (not bit for bit), here on weights of a trained policy's
    scale (a fresh policy's last layer is near zero) and a std away from its initial one."""
    algo = make_algorithm(name, OBS_DIM, F, M, seed=0, **{**SMALL, "hidden_sizes": hidden_sizes})
    with torch.no_grad():
        for parameter in algo.policy.parameters():
            parameter.add_(0.3 * torch.randn(parameter.shape, generator=torch.Generator().manual_seed(1)))
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(40, OBS_DIM)).astype(np.float32)
    acting_context = algo.acting_context(obs, algo.sample_context(40, rng))
    sampler = CompiledSampler(algo.policy, np.random.default_rng(7))
    actions, logp = sampler(obs, acting_context)
    assert actions.dtype == np.float32 and logp.dtype == np.float32 and actions.shape == (40, 2)
    with torch.no_grad():
        dist = algo.policy(torch.cat([torch.from_numpy(obs), torch.from_numpy(acting_context)], dim=1))
        noise = torch.from_numpy(np.random.default_rng(7).standard_normal((40, 2), dtype=np.float32))
        expected = dist.mean + dist.stddev * noise
        expected_logp = log_prob(dist, torch.from_numpy(actions))
    assert dist.mean.abs().max() > 0.5  # weights that matter
    np.testing.assert_allclose(actions, expected.numpy(), rtol=1e-5, atol=1e-5)
    # The log-prob takes (action - mean)^2 / std^2: float32 rounding of means of a few units, over
    # the std's square, moves it by some 1e-5 in either path.
    np.testing.assert_allclose(logp, expected_logp.numpy(), rtol=1e-5, atol=1e-4)
    with pytest.raises(ValueError, match="must make"):
        sampler(obs[:, 1:], acting_context)


def test_a_compiled_sampler_keeps_the_weights_it_was_made_with_and_draws_from_its_seed():
    """A sampler is a snapshot (a rollout's weights stay as they are); the next one made sees the
    policy's new weights, and the same generator state gives the same draws."""
    algo = make_algorithm("ippo", OBS_DIM, F, M, seed=0, **SMALL)
    obs = np.random.default_rng(0).normal(size=(5, OBS_DIM)).astype(np.float32)
    none = np.zeros((5, 0), np.float32)
    algo.generator.manual_seed(3)
    before = algo.compiled_sampler()
    algo.generator.manual_seed(3)
    again = algo.compiled_sampler()
    assert before is not None and again is not None
    np.testing.assert_array_equal(before(obs, none)[0], again(obs, none)[0])
    with torch.no_grad():
        algo.policy.log_std.fill_(-3.0)  # new weights after the snapshots
    after = algo.compiled_sampler()
    assert after is not None
    np.testing.assert_allclose(after.std, np.exp([-3.0, -3.0]), rtol=1e-6)
    assert (before.std > after.std).all()


def test_squash_shortcut_is_the_concatenation():
    """Omega's squash without learned objective weights takes a shortcut; it must equal the general form."""
    algo = make_algorithm("sfdpo", OBS_DIM, F, M, seed=0, **SMALL)
    z = torch.randn(9, algo.context_dim, generator=torch.Generator().manual_seed(0))
    assert algo.omega.n_learned_objective == 0
    assert torch.equal(algo.omega.squash(z), torch.cat([torch.tanh(z[:, :0]), torch.sigmoid(z)], dim=-1))


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_state_dict_round_trip(name):
    algo = make_algorithm(name, OBS_DIM, F, M, seed=0, **SMALL)
    algo.update(make_batch(algo))  # so the state differs from a fresh init
    obs = np.random.default_rng(3).normal(size=(6, OBS_DIM)).astype(np.float32)
    context = algo.sample_context(6, np.random.default_rng(3))

    clone = make_algorithm(name, OBS_DIM, F, M, seed=123, **SMALL)
    clone.load_state_dict(algo.state_dict())
    for deterministic in (True, False):  # stochastic too: the generator state travels along
        a1, l1 = algo.act(obs, context, deterministic)
        a2, l2 = clone.act(obs, context, deterministic)
        np.testing.assert_array_equal(a1, a2)
        np.testing.assert_array_equal(l1, l2)

    if name == "sfdpo":  # a checkpoint of another configuration fails with one clear line
        with pytest.raises(ValueError, match="critics"):
            make_algorithm(name, OBS_DIM, F, M, seed=0, social=False, **SMALL).load_state_dict(algo.state_dict())

    worker = make_algorithm(name, OBS_DIM, F, M, seed=7, **SMALL)
    worker.load_actor_state_dict(algo.actor_state_dict())
    np.testing.assert_array_equal(worker.act(obs, context, True)[0], algo.act(obs, context, True)[0])
    if name == "copo":  # the worker draws phi from the learner's LCF distribution
        np.testing.assert_array_equal(
            worker.sample_context(4, np.random.default_rng(0)), algo.sample_context(4, np.random.default_rng(0))
        )


def test_seed_makes_runs_identical():
    a = make_algorithm("sfdpo", OBS_DIM, F, M, seed=5, **SMALL)
    b = make_algorithm("sfdpo", OBS_DIM, F, M, seed=5, **SMALL)
    batch = make_batch(make_algorithm("sfdpo", OBS_DIM, F, M, seed=99, **SMALL))  # leaves a's and b's RNG alone
    assert a.update(batch) == b.update(batch)


def test_make_algorithm_errors():
    with pytest.raises(ValueError, match="ippo"):
        make_algorithm("mappo", OBS_DIM, F, M, seed=0)
    with pytest.raises(ValueError, match="lcf_lr"):
        make_algorithm("ippo", OBS_DIM, F, M, seed=0, lcf_lr=1e-4)
    with pytest.raises(ValueError, match="gamma"):
        make_algorithm("ippo", OBS_DIM, F, M, seed=0, gamma=1.5)
    assert make_algorithm("ippo", OBS_DIM, F, M, seed=0, hidden_sizes=[8]).config.hidden_sizes == (8,)


def test_a_retired_setting_is_dropped_at_its_retired_value_and_refused_at_another():
    """Runs and checkpoints from before a knob's retirement still hold it (sfdpo_sumo/retired.py)."""
    from sfdpo_sumo.errors import UserError
    from sfdpo_sumo.retired import LAST_COMMIT

    kept = make_algorithm("ippo", OBS_DIM, F, M, seed=0, value_norm=False, **SMALL)
    plain = make_algorithm("ippo", OBS_DIM, F, M, seed=0, **SMALL)
    assert kept.config == plain.config
    assert kept.critic.state_dict().keys() == plain.critic.state_dict().keys()
    with pytest.raises(UserError, match=f"ippo config: value_norm=True was retired.*{LAST_COMMIT}") as refused:
        make_algorithm("ippo", OBS_DIM, F, M, seed=0, value_norm=True, **SMALL)
    assert "\n" not in str(refused.value)


@pytest.mark.parametrize("average", [None, {"updates": 0, "actor": None}])
def test_a_checkpoint_from_before_the_actor_average_was_retired_loads(average):
    algo = make_algorithm("ippo", OBS_DIM, F, M, seed=0, **SMALL)
    algo.update(make_batch(algo))
    state = algo.state_dict()
    if average is not None:
        state["average"] = average
    clone = make_algorithm("ippo", OBS_DIM, F, M, seed=1, **SMALL)
    clone.load_state_dict(state)
    assert all(torch.equal(a, b) for a, b in zip(clone.policy.parameters(), algo.policy.parameters()))
    state["average"] = {"updates": 1, "actor": algo.actor_state_dict()}
    with pytest.raises(ValueError, match="running average of the actor"):
        clone.load_state_dict(state)


# --- the batch -----------------------------------------------------------------------------------


def test_batch_validation_and_concat():
    algo = make_algorithm("ippo", OBS_DIM, F, M, seed=0, **SMALL)
    b1, b2 = make_batch(algo, seed=1), make_batch(algo, seed=2)
    merged = RolloutBatch.concat([b1, b2])
    merged.validate(OBS_DIM, F, 0)
    assert len(merged) == len(b1) + len(b2)
    assert torch.unique(merged.traj_id).numel() == torch.unique(b1.traj_id).numel() * 2
    shifted = merged.group[len(b1) :]
    assert torch.equal(shifted[shifted >= 0] - len(b1), b2.group[b2.group >= 0])

    bad = make_batch(algo)
    bad.done[0] = 1.0  # a "terminal" in the middle of a trajectory
    with pytest.raises(ValueError, match="done"):
        algo.update(bad)
    bad = make_batch(algo)
    bad.neighbours[0, 0] = len(bad) - 1  # a row of another step
    with pytest.raises(ValueError, match="step_id"):
        algo.update(bad)


# --- learning --------------------------------------------------------------------------------


@pytest.mark.slow
def test_ippo_learns_a_one_step_bandit():
    """Reward -(|a - a*|^2) on one-step episodes: PPO must move the mean towards a* and shrink std."""
    algo = make_algorithm("ippo", OBS_DIM, F, M, seed=0, hidden_sizes=(32, 32), lr=3e-3, epochs=4, minibatch_size=128)
    rng = np.random.default_rng(0)
    target = np.array([0.5, -0.3], dtype=np.float32)
    n = 256

    def rollout() -> tuple[RolloutBatch, float]:
        obs = rng.normal(size=(n, OBS_DIM)).astype(np.float32)
        obs[:, -F:] = 0.5
        actions, logp = algo.act(obs, algo.sample_context(n, rng))
        features = np.zeros((n, F), dtype=np.float32)
        features[:, 0] = -((actions - target) ** 2).sum(axis=1)
        t = torch.as_tensor
        batch = RolloutBatch(
            obs=t(obs),
            context=torch.zeros(n, 0),
            actions=t(actions),
            logp=t(logp),
            features=t(features),
            persona_w=torch.ones(n, F),
            free_flow=t(features),
            traj_id=torch.arange(n),
            step_id=torch.arange(n),
            done=torch.ones(n),
            neighbours=torch.zeros(n, 0, dtype=torch.int64),
            group=torch.arange(n)[:, None],
        )
        return batch, float(features[:, 0].mean())

    _, initial = rollout()
    for _ in range(60):
        batch, _ = rollout()
        algo.update(batch)
    _, final = rollout()
    assert final > initial + 0.5, (initial, final)
