"""The rollout batch the training loop hands to `Algorithm.update`, and the index helpers on it.

A batch is flat over agent-steps (one row = one agent at one env step). Rows of one trajectory are
contiguous and in time order; `neighbours` and `group` hold row indices into the same batch
(-1 padded), so per-step interactions can be computed with gathers instead of Python loops.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import torch
from torch import Tensor

_FLOAT_FIELDS = ("obs", "context", "actions", "logp", "features", "persona_w", "free_flow", "done")
_INDEX_FIELDS = ("traj_id", "step_id", "neighbours", "group")


@dataclass
class RolloutBatch:
    """Flat over agent-steps; float32 / int64 torch tensors. Every trajectory in it is complete."""

    obs: Tensor  # [N, obs_dim]; its last feature_dim entries are the persona weights scaled to [0, 1]
    context: Tensor  # [N, C] from Algorithm.sample_context (CoPO: LCF angle phi, C=1; else C=0)
    actions: Tensor  # [N, 2] unclipped Gaussian samples returned by act()
    logp: Tensor  # [N] log-prob of actions under the acting policy
    features: Tensor  # [N, F] reward features B(o, u): progress, comfort, safety, goal, courtesy, harmony
    persona_w: Tensor  # [N, F] persona weights (env reward = persona_w . features)
    free_flow: Tensor  # [N, F] features the agent would have had alone at the speed limit
    traj_id: Tensor  # [N] int; one trajectory = one agent in one episode, contiguous, time-ordered
    step_id: Tensor  # [N] int; equal = same env step of the same episode
    done: Tensor  # [N] 1.0 on the last row of each trajectory (terminal, no bootstrap)
    neighbours: Tensor  # [N, Kn] int rows (same step_id) of OTHER agents within 40 m, -1 padded
    group: Tensor  # [N, Kg] int rows of the interaction group at that step, incl. itself, -1 padded

    def __len__(self) -> int:
        return int(self.obs.shape[0])

    def to(self, device: torch.device | str) -> RolloutBatch:
        return dataclasses.replace(self, **{f.name: getattr(self, f.name).to(device) for f in dataclasses.fields(self)})

    def validate(self, obs_dim: int, feature_dim: int, context_dim: int) -> None:
        """Raise ValueError with one clear line if the batch breaks the layout the learners rely on."""
        n = len(self)
        if n == 0:
            raise ValueError("RolloutBatch is empty")
        expected = {
            "obs": (n, obs_dim),
            "context": (n, context_dim),
            "actions": (n, 2),
            "logp": (n,),
            "features": (n, feature_dim),
            "persona_w": (n, feature_dim),
            "free_flow": (n, feature_dim),
            "traj_id": (n,),
            "step_id": (n,),
            "done": (n,),
        }
        for name, shape in expected.items():
            got = tuple(getattr(self, name).shape)
            if got != shape:
                raise ValueError(f"RolloutBatch.{name} has shape {got}, expected {shape}")
        for name in ("neighbours", "group"):
            t = getattr(self, name)
            if t.dim() != 2 or t.shape[0] != n:
                raise ValueError(f"RolloutBatch.{name} has shape {tuple(t.shape)}, expected ({n}, K)")
        for name in _INDEX_FIELDS:
            if getattr(self, name).dtype != torch.int64:
                raise ValueError(f"RolloutBatch.{name} must be int64, got {getattr(self, name).dtype}")
        for name in _FLOAT_FIELDS:
            if not torch.isfinite(getattr(self, name)).all():
                raise ValueError(f"RolloutBatch.{name} contains NaN or inf")

        # done must sit exactly on the last row of each trajectory, and trajectories must be
        # contiguous: GAE reads trajectory boundaries from done alone.
        last_row = torch.ones(n, dtype=torch.bool, device=self.done.device)
        last_row[:-1] = self.traj_id[1:] != self.traj_id[:-1]
        if not torch.equal(self.done > 0.5, last_row):
            raise ValueError("RolloutBatch.done must be 1 exactly on the last row of each trajectory")
        if int(last_row.sum()) != int(torch.unique(self.traj_id).numel()):
            raise ValueError("RolloutBatch: rows of a trajectory must be contiguous (a traj_id repeats)")

        rows = torch.arange(n, device=self.obs.device)
        for name in ("neighbours", "group"):
            idx = getattr(self, name)
            if idx.numel() == 0:
                continue
            if int(idx.min()) < -1 or int(idx.max()) >= n:
                raise ValueError(f"RolloutBatch.{name} holds a row index outside [-1, {n})")
            valid = idx >= 0
            same_step = self.step_id[idx.clamp(min=0)] == self.step_id[:, None]
            if not bool(same_step[valid].all()):
                raise ValueError(f"RolloutBatch.{name} points at a row of another step_id")
        if self.neighbours.numel() and bool((self.neighbours == rows[:, None]).any()):
            raise ValueError("RolloutBatch.neighbours must not contain the agent itself")

    @staticmethod
    def concat(batches: Sequence[RolloutBatch]) -> RolloutBatch:
        """Stack batches (e.g. from several workers) into one, keeping every index valid.

        Row indices in neighbours/group are shifted by each part's row offset, and traj_id/step_id
        are shifted so that ids of different parts never collide.
        """
        if not batches:
            raise ValueError("RolloutBatch.concat needs at least one batch")
        parts: dict[str, list[Tensor]] = {f.name: [] for f in dataclasses.fields(RolloutBatch)}
        row_offset, traj_offset, step_offset = 0, 0, 0
        k_nei = max(b.neighbours.shape[1] for b in batches)
        k_grp = max(b.group.shape[1] for b in batches)
        for b in batches:
            for name in _FLOAT_FIELDS:
                parts[name].append(getattr(b, name))
            for name, width in (("neighbours", k_nei), ("group", k_grp)):
                idx = getattr(b, name)
                shifted = torch.where(idx >= 0, idx + row_offset, idx)
                pad = torch.full((idx.shape[0], width - idx.shape[1]), -1, dtype=idx.dtype, device=idx.device)
                parts[name].append(torch.cat([shifted, pad], dim=1))
            # Remap ids to 0..k-1 per part before offsetting, so arbitrary worker ids stay unique.
            traj = torch.unique(b.traj_id, return_inverse=True)[1]
            step = torch.unique(b.step_id, return_inverse=True)[1]
            parts["traj_id"].append(traj + traj_offset)
            parts["step_id"].append(step + step_offset)
            row_offset += len(b)
            traj_offset += int(traj.max()) + 1 if len(b) else 0
            step_offset += int(step.max()) + 1 if len(b) else 0
        return RolloutBatch(**{name: torch.cat(ts, dim=0) for name, ts in parts.items()})


def gather_mean(values: Tensor, index: Tensor, empty_value: Tensor) -> Tensor:
    """Mean of values[index[i, k]] over the valid (>= 0) k of each row; empty_value where none is valid."""
    valid = index >= 0
    gathered = values[index.clamp(min=0)] * valid
    count = valid.sum(dim=1)
    mean = gathered.sum(dim=1) / count.clamp(min=1)
    return torch.where(count > 0, mean, empty_value)


def step_mean(values: Tensor, step_id: Tensor) -> Tensor:
    """For each row, the mean of values over all rows sharing its step_id."""
    _, inverse = torch.unique(step_id, return_inverse=True)
    n_steps = int(inverse.max()) + 1
    sums = torch.zeros(n_steps, dtype=values.dtype, device=values.device).index_add_(0, inverse, values)
    counts = torch.bincount(inverse, minlength=n_steps).to(values.dtype)
    return (sums / counts)[inverse]


def members_with_self(group: Tensor) -> tuple[Tensor, Tensor]:
    """Group member rows and their validity mask, with each row itself guaranteed in its group once.

    The interface says group includes the agent itself; we do not rely on it: entries equal to the
    row are dropped and the row is put in column 0, so a group missing itself (or listing it twice)
    still gives the right mean / min.
    """
    n = group.shape[0]
    rows = torch.arange(n, device=group.device)[:, None]
    others = torch.where(group == rows, torch.full_like(group, -1), group)
    members = torch.cat([rows, others], dim=1)
    return members, members >= 0
