"""Sec. 5.1: the Policy Library (Definition 3) and PLPR (Table 3)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .domain import OFFICE, Domain
from .results import ResultFileError, load_npz, save_npz


class PolicyLibrary:
    """A set of policies Pi_1 .. Pi_n, each with the goal cell of the task it solves.

    ``policies`` is an (n x S) int8 array, one action per state; ``goals``
    an (n x 2) array of (x, y) goal cells.
    """

    def __init__(self, domain: Domain = OFFICE, policies=None, goals=None):
        self.domain = domain
        S = domain.n_states
        self.policies = np.zeros((0, S), np.int8) if policies is None else np.asarray(policies, np.int8).reshape(-1, S)
        self.goals = np.zeros((0, 2), np.int64) if goals is None else np.asarray(goals, np.int64).reshape(-1, 2)
        if len(self.policies) != len(self.goals):
            raise ValueError(f"goals: {len(self.goals)} goals for {len(self.policies)} policies")

    def add(self, policy, goal) -> "PolicyLibrary":
        from .reuse import check_policy

        p = check_policy("policy", policy, self.domain)
        self.policies = np.vstack([self.policies, p[None, :]])
        self.goals = np.vstack([self.goals, np.asarray(goal, np.int64).reshape(1, 2)])
        return self

    def __len__(self) -> int:
        return len(self.policies)

    @property
    def size(self) -> int:
        return len(self)

    def __iter__(self):
        return iter(self.policies)

    def __getitem__(self, i):
        return self.policies[i]

    def save(self, path: str | Path, params: dict | None = None) -> Path:
        return save_npz(path, {"policies": self.policies, "goals": self.goals,
                               "shape": np.array(self.domain.shape)}, params or {})

    @classmethod
    def load(cls, path: str | Path, domain: Domain = OFFICE) -> "PolicyLibrary":
        arrays, _ = load_npz(path)
        if tuple(arrays["shape"]) != domain.shape:
            raise ResultFileError(
                f"{path}: a library of a {tuple(arrays['shape'])} domain; this domain is {domain.shape}")
        return cls(domain, arrays["policies"], arrays["goals"])
