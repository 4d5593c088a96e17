"""Settings that were tried, measured and retired (experiments/README.md, the knob ledger).

Runs and checkpoints made before a knob was retired still carry it. Each retired key keeps the one
value under which today's code does what the run did: a run that had it is read as if it was never
set; a run that had another value is refused in one line, naming the commit that still has the knob.
"""

from __future__ import annotations

from typing import Any

from sfdpo_sumo.errors import UserError

# The last commit with every knob below (check it out to rerun a study that used one).
LAST_COMMIT = "58ede15"

# Scenario settings (scenario.toml, --set, a checkpoint's env_options).
RETIRED_SETTINGS: dict[str, object] = {
    "timeout_penalty": 0.0,
    "conflict_cost": 0.0,
    "shield_cost": 0.0,
    "shield_cost_scaled": False,
    "shield_safe_speed": True,
    "gap_encoding": "tanh",
    "shield_stop_margin": 0.5,
}

# Retired settings that runs recorded only from some commit on: a run or checkpoint without the key
# was made with this value (and is refused, as it differs from the retired one).
UNRECORDED: dict[str, object] = {"gap_encoding": "linear", "shield_stop_margin": 0.0}

# A method's config (--algo-set, a run's algo_config); the PPO fields every method shares.
RETIRED_ALGO_CONFIG: dict[str, object] = {
    "clip_per_network": False,
    "value_norm": False,
    "anneal_lr": False,
    "average_from": None,
    "learn_shield_actions": False,
    "shield_imitation": 0.0,
    "share_crash_cost": False,
    "final_log_std": None,
}

# The trainer's own settings (a run's config.json).
RETIRED_TRAIN_CONFIG: dict[str, object] = {
    "overlap_sampling": False,
}


def without_retired(values: dict[str, Any], retired: dict[str, object], source: str) -> dict[str, Any]:
    """`values` less its retired keys, each of which must hold its retired value (else UserError)."""
    kept = {}
    for key, value in values.items():
        if key not in retired:
            kept[key] = value
        elif value != retired[key] or isinstance(value, bool) != isinstance(retired[key], bool):
            raise UserError(
                f"{source}: {key}={value!r} was retired (only {key}={retired[key]!r} is left, see the knob "
                f"ledger in experiments/README.md); check out commit {LAST_COMMIT} to run with it"
            )
    return kept
