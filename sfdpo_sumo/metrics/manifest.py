"""The manifest of committed runs (experiments/results/manifest.csv): one row per policy file, with
the hash of the settings it was trained with and the sha256 of the policy and of each evaluation's
episodes.csv, so a table's inputs can be checked without reading every file."""

from __future__ import annotations

import csv
import hashlib
import json
from pathlib import Path

import torch

COLUMNS = ("run", "algo", "settings_sha256", "policy_sha256", "env_steps", "evaluations")


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def manifest_row(policy: Path, root: Path) -> dict:
    """The row of one policy file (its run folder relative to `root`)."""
    state = torch.load(policy, map_location="cpu", weights_only=True)
    config = state["config"]
    settings = json.dumps({k: config.get(k) for k in ("algo", "env_options", "algo_config")}, sort_keys=True)
    evaluations = sorted(p.parent for p in policy.parent.glob("*/episodes.csv"))
    return {
        "run": policy.parent.relative_to(root).as_posix(),
        "algo": config["algo"],
        "settings_sha256": hashlib.sha256(settings.encode()).hexdigest()[:16],
        "policy_sha256": sha256(policy)[:16],
        "env_steps": state.get("env_steps", ""),
        "evaluations": " ".join(f"{e.name}:{sha256(e / 'episodes.csv')[:16]}" for e in evaluations),
    }


POLICY_FILES = ("final_policy.pt", "best_policy.pt")  # the policy a table shows, per run


def committed_policies(root: Path) -> list[Path]:
    """Each run's policy file under `root` (its final policy, or its best where a study tables that)."""
    found: dict[Path, Path] = {}
    for name in reversed(POLICY_FILES):  # the final policy wins where a run has both
        found |= {p.parent: p for p in root.rglob(name)}
    return sorted(found.values())


def write_manifest(root: Path, out: Path) -> int:
    """Every committed policy under `root`, one row each, sorted by run; returns the row count."""
    rows = [manifest_row(p, root) for p in committed_policies(root)]
    with open(out, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(sorted(rows, key=lambda r: r["run"]))
    return len(rows)
