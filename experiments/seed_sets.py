"""The experiments' traffic seed sets, and the frozen test set that only Table 1's final tabulation reads.

Development: probes, forensics and every choice of a setting (7000-7399; Table 1's 5000-5099 and
9000-9099 served development too, so they are development sets now). The networks table's held-out
seeds (20000-20099) are read by that table only. The test set (60000-60099) was touched by nothing
before it was frozen; `python experiments/table1/run.py --final` evaluates on it, and every other
script here refuses it.
"""

from __future__ import annotations

DEVELOPMENT_FIRST = 7000
NETWORKS_HELD_OUT_FIRST = 20000
TEST_FIRST, TEST_EPISODES = 60000, 100
TEST_SEEDS = range(TEST_FIRST, TEST_FIRST + TEST_EPISODES)


def refuse_test_seeds(first: int, episodes: int, what: str) -> None:
    """Stop, in one line, where seeds first .. first + episodes - 1 reach into the frozen test set."""
    if first < TEST_SEEDS.stop and TEST_SEEDS.start < first + episodes:
        raise SystemExit(
            f"error: {what} would read traffic seeds {first}-{first + episodes - 1}, which reach the frozen "
            f"test set {TEST_SEEDS.start}-{TEST_SEEDS.stop - 1} (experiments/seed_sets.py): only Table 1's "
            "final tabulation reads it (experiments/table1/run.py --final); use development seeds from "
            f"{DEVELOPMENT_FIRST}"
        )
