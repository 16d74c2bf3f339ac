"""Foothold learning: the oracle, labels, L1-LR (cvxpy) and random forests, and the cost map.

``compute_costmap(heightmap, model)`` turns a terrain into a :class:`CostMap` (cost in [0, 1],
1 = worst) with the shipped default L1-LR model (``model=None``), the oracle (``"oracle"``), a
model file or a :class:`FootholdModel`; ``load_model`` / ``save_model`` handle model files.
"""

from hexopt.learning.costmap import CostMap, compute_costmap
from hexopt.learning.forest import ForestConfig, train_forest
from hexopt.learning.model import (
    FeatureSpec,
    FootholdModel,
    ForestModel,
    L1LogisticModel,
    OracleModel,
    oracle_model,
)
from hexopt.learning.model_io import load_default_model, load_model, save_model
from hexopt.learning.oracle import OracleConfig, evaluate_patches, oracle_cost, oracle_labels

__all__ = [
    "CostMap",
    "FeatureSpec",
    "ForestConfig",
    "FootholdModel",
    "ForestModel",
    "L1LogisticModel",
    "OracleConfig",
    "OracleModel",
    "compute_costmap",
    "evaluate_patches",
    "load_default_model",
    "load_model",
    "oracle_cost",
    "oracle_labels",
    "oracle_model",
    "save_model",
    "train_forest",
]
