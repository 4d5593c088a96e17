"""The reward features' names and order: the one place they are defined.

The env writes its feature vectors in this order (env/features.py), the personas' weights follow it
(scenario/), and the learners name their logged columns after it (algos/sfdpo.py). It imports
nothing, so every layer may import it, algos/ included.
"""

FEATURES = ("progress", "comfort", "safety", "goal", "courtesy", "harmony")
N_OBJECTIVE = 4  # progress, comfort, safety, goal; the rest are subjective (social) features
