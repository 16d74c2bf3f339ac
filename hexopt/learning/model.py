"""Foothold models: what turns height patches into a foothold cost in [0, 1] (1 = worst).

Every model records the :class:`FeatureSpec` it was trained with — the input kind (template
features or raw relative heights), the template bank and its checksum, the bandwidth ``h``, the
patch size and convention, and the map resolution — because a model is only meaningful on
patches built the same way. :meth:`FootholdModel.check_terrain` raises
:class:`~hexopt.errors.ModelMismatchError` when a map's resolution differs.

- :class:`L1LogisticModel`: L1-LR on template features (:mod:`hexopt.learning.l1_logistic`);
  the cost is the probability of "bad".
- :class:`ForestModel`: a scikit-learn random forest on the raw patch heights
  (:mod:`hexopt.learning.forest`); classifier → probability of "bad", regressor → the predicted
  oracle cost.
- :class:`OracleModel`: the oracle itself (:mod:`hexopt.learning.oracle`), no training.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexopt.errors import ConfigError, ModelMismatchError
from hexopt.learning.oracle import OracleConfig, evaluate_patches

RESOLUTION_RTOL = 1e-6
INPUT_KINDS = ("templates", "robust", "raw")


@dataclass(frozen=True)
class FeatureSpec:
    """How a model's inputs are made from a height map.

    Attributes:
        kind: ``"templates"`` (the seed's template features), ``"robust"`` (template features of
            clipped heights at two scales, :mod:`hexopt.features.robust`) or ``"raw"`` (the
            ``size²`` patch heights).
        patch_size: Patch side [cells] (robust: ``(bank size − 1) · stride + 1``).
        relative_to_centre: Patch heights are relative to the centre cell.
        resolution: Map resolution the model was trained on [m/cell].
        bank: Template bank name (``"115"``, ``"51"``); None for raw inputs.
        h: Kernel bandwidth [m⁻²]; None for raw inputs.
        bank_checksum: The bank's checksum (:meth:`TemplateBank.signature`) at training time.
        clip: Robust features: heights clipped to ``±clip`` [m] about the centre.
        stride: Robust features: cell step of the coarse scale.

    """

    kind: str
    patch_size: int = 11
    relative_to_centre: bool = True
    resolution: float = 0.01
    bank: str | None = None
    h: float | None = None
    bank_checksum: float | None = None
    clip: float | None = None
    stride: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in INPUT_KINDS:
            raise ConfigError("kind", self.kind, f"input kind must be one of {INPUT_KINDS}")
        if self.kind != "raw" and (self.bank is None or self.h is None):
            raise ConfigError("bank/h", (self.bank, self.h), "template features need a bank and h")
        if self.kind == "robust" and (self.clip is None or self.stride is None):
            raise ConfigError("clip/stride", (self.clip, self.stride), "robust features need both")
        if not (np.isfinite(self.resolution) and self.resolution > 0):
            raise ConfigError("resolution", self.resolution, "must be > 0 [m/cell]")

    @classmethod
    def templates(
        cls, bank_name: str, h: float, resolution: float, patch_size: int = 11
    ) -> FeatureSpec:
        """Return the spec of template features of the named shipped bank."""
        from hexopt.features import template_bank

        bank = template_bank(bank_name, patch_size)
        checksum = float(bank.signature()["checksum"])  # type: ignore[arg-type]
        return cls("templates", patch_size, True, float(resolution), bank_name, float(h), checksum)

    @classmethod
    def robust(
        cls,
        bank_name: str,
        h: float,
        resolution: float,
        clip: float | None = None,
        stride: int | None = None,
        bank_size: int = 11,
    ) -> FeatureSpec:
        """Return the spec of robust features (:mod:`hexopt.features.robust`) of a bank."""
        from hexopt.features import template_bank
        from hexopt.features.robust import DEFAULT_CLIP, DEFAULT_STRIDE, robust_patch_size

        clip = DEFAULT_CLIP if clip is None else float(clip)
        stride = DEFAULT_STRIDE if stride is None else int(stride)
        bank = template_bank(bank_name, bank_size)
        checksum = float(bank.signature()["checksum"])  # type: ignore[arg-type]
        size = robust_patch_size(bank_size, stride)
        return cls(
            "robust", size, True, float(resolution), bank_name, float(h), checksum, clip, stride
        )

    @property
    def bank_size(self) -> int:
        """Side [cells] of the template bank's templates."""
        if self.kind == "robust":
            return (self.patch_size - 1) // int(self.stride or 1) + 1
        return self.patch_size

    def patch_spec(self) -> Any:
        """Return the :class:`hexopt.features.PatchSpec` of this spec."""
        from hexopt.features import PatchSpec

        return PatchSpec(size=self.patch_size, relative_to_centre=self.relative_to_centre)

    def template_bank(self) -> Any:
        """Return the template bank, checked against the recorded checksum.

        Raises:
            ModelMismatchError: the shipped bank of that name has changed since training.

        """
        from hexopt.features import template_bank

        if self.bank is None:
            raise ConfigError("bank", None, "raw-height models have no template bank")
        bank = template_bank(self.bank, self.bank_size)
        checksum = float(bank.signature()["checksum"])  # type: ignore[arg-type]
        if self.bank_checksum is not None and not np.isclose(checksum, self.bank_checksum):
            raise ModelMismatchError(
                f"template bank {self.bank!r} has checksum {checksum}, the model was trained "
                f"with {self.bank_checksum}",
                hint="retrain the model with this version of hexopt",
            )
        return bank

    @property
    def bandwidth(self) -> float:
        """Kernel bandwidth ``h`` [m⁻²] of template features."""
        if self.h is None:
            raise ConfigError("h", None, "raw-height models have no kernel bandwidth")
        return float(self.h)

    def check_resolution(self, resolution: float, what: str = "height map") -> None:
        """Raise :class:`ModelMismatchError` unless ``resolution`` equals the trained one."""
        if not np.isclose(resolution, self.resolution, rtol=RESOLUTION_RTOL, atol=0.0):
            raise ModelMismatchError(
                f"{what} has resolution {resolution} m/cell but the model was trained at "
                f"{self.resolution} m/cell",
                hint=f"resample the terrain to {self.resolution} m/cell or retrain the model",
            )

    def check_patches(self, patches: NDArray) -> None:
        """Raise :class:`ModelMismatchError` unless ``patches`` are ``[N, size, size]``."""
        if patches.ndim != 3 or patches.shape[1:] != (self.patch_size, self.patch_size):
            raise ModelMismatchError(
                f"patches of shape {patches.shape[1:]} given to a model trained on "
                f"{self.patch_size} × {self.patch_size} patches",
                hint=f"extract {self.patch_size} × {self.patch_size} patches",
            )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return asdict(self)

    def features_of(self, patches: NDArray) -> NDArray[np.float64]:
        """Return the model inputs ``[N, n]`` of patches ``[N, size, size]`` [m]."""
        self.check_patches(patches)
        if self.kind == "raw":
            return patches.reshape(patches.shape[0], -1)
        if self.kind == "robust":
            from hexopt.features.robust import robust_features

            bank = self.template_bank()
            clip, stride = float(self.clip), int(self.stride)  # type: ignore[arg-type]
            return robust_features(patches, bank, self.bandwidth, clip, stride, self.resolution)
        from hexopt.features import patch_features

        return patch_features(patches, self.template_bank(), self.bandwidth)


@dataclass(frozen=True, eq=False)
class FootholdModel(ABC):
    """A trained (or rule-based) foothold cost model; subclasses implement :meth:`cost`.

    Attributes:
        name: Short name for reports and plots.
        spec: How inputs are made (see :class:`FeatureSpec`).
        info: Training facts (data, seeds, accuracies), recorded in the model file.

    """

    name: str
    spec: FeatureSpec
    info: dict[str, Any] = field(default_factory=dict)

    kind: str = field(default="", init=False)

    @abstractmethod
    def cost_from_inputs(self, inputs: NDArray) -> NDArray[np.float64]:
        """Cost ``[N]`` in [0, 1] from model inputs ``[N, n]`` (:meth:`FeatureSpec.features_of`)."""

    def cost(self, patches: ArrayLike) -> NDArray[np.float64]:
        """Cost ``[N]`` in [0, 1] (1 = worst) of patches ``[N, size, size]`` [m]."""
        array = np.asarray(patches, dtype=np.float64)
        array = array[None] if array.ndim == 2 else array
        return self.cost_from_inputs(self.spec.features_of(array))

    def predict(self, patches: ArrayLike) -> NDArray[np.int64]:
        """Labels ``[N]``: +1 good (cost ≤ 0.5), −1 bad."""
        return np.where(self.cost(patches) > 0.5, -1, 1).astype(np.int64)

    def check_terrain(self, heightmap: Any) -> None:
        """Raise :class:`ModelMismatchError` if the map's resolution is not the trained one."""
        self.spec.check_resolution(heightmap.resolution)


@dataclass(frozen=True, eq=False)
class L1LogisticModel(FootholdModel):
    """L1-LR on template features; cost = probability of "bad" = ``1 / (1 + exp(wᵀx + b))``.

    Attributes:
        weights: ``[n_templates]`` weights ``w``.
        intercept: Intercept ``b``.
        lam: The ``λ`` it was trained with.

    """

    weights: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    intercept: float = 0.0
    lam: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", "l1_logistic")
        weights = np.asarray(self.weights, dtype=np.float64).ravel()
        if self.spec.kind == "raw":
            raise ConfigError("spec.kind", self.spec.kind, "L1-LR works on template features")
        object.__setattr__(self, "weights", weights)

    @property
    def n_nonzero(self) -> int:
        """Number of weights with ``|w| > 1e-6``."""
        return int(np.count_nonzero(np.abs(self.weights) > 1e-6))

    def cost_from_inputs(self, inputs: NDArray) -> NDArray[np.float64]:
        """Probability of "bad" for features ``[..., n]``; NaN features give NaN."""
        from scipy.special import expit

        if inputs.shape[-1] != self.weights.size:
            raise ModelMismatchError(
                f"{inputs.shape[-1]} features given to a model with {self.weights.size} weights",
                hint=f"use the template bank {self.spec.bank!r}",
            )
        return expit(-(np.asarray(inputs, dtype=np.float64) @ self.weights + self.intercept))


@dataclass(frozen=True, eq=False)
class ForestModel(FootholdModel):
    """A scikit-learn random forest on raw patch heights.

    Attributes:
        estimator: A fitted ``RandomForestClassifier`` (labels ±1) or ``RandomForestRegressor``
            (oracle cost).

    """

    estimator: Any = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", "forest")
        if self.estimator is None or not hasattr(self.estimator, "estimators_"):
            raise ConfigError("estimator", self.estimator, "must be a fitted scikit-learn forest")

    @property
    def is_classifier(self) -> bool:
        """Whether the forest classifies (±1) rather than regresses the cost."""
        return hasattr(self.estimator, "classes_")

    def cost_from_inputs(self, inputs: NDArray) -> NDArray[np.float64]:
        """Probability of "bad" (classifier) or predicted cost (regressor), clipped to [0, 1]."""
        if self.is_classifier:
            classes = list(self.estimator.classes_)
            proba = self.estimator.predict_proba(inputs)
            return proba[:, classes.index(-1)] if -1 in classes else np.zeros(len(inputs))
        return np.clip(self.estimator.predict(inputs), 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class OracleModel(FootholdModel):
    """The oracle's cost, as a model (no training; valid at any resolution it can resolve).

    Attributes:
        config: Oracle parameters.

    """

    config: OracleConfig = field(default_factory=OracleConfig)

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", "oracle")

    def cost_from_inputs(self, inputs: NDArray) -> NDArray[np.float64]:
        """Oracle cost of raw inputs ``[N, size²]`` at the spec's resolution."""
        size = self.spec.patch_size
        patches = inputs.reshape(-1, size, size)
        return evaluate_patches(patches, self.spec.resolution, self.config).cost

    def check_terrain(self, heightmap: Any) -> None:
        """Accept any resolution: the oracle adapts to it."""


#: Reach [m] of the oracle's patch as a cost-map model: ±15 cm (31 × 31 at 1 cm), the default
#: ``clearance_radius`` of its rim test.
ORACLE_PATCH_REACH = 0.15


def oracle_model(
    resolution: float = 0.01, config: OracleConfig | None = None, patch_size: int | None = None
) -> OracleModel:
    """Return the oracle as a :class:`FootholdModel` for maps of ``resolution`` [m/cell].

    The patch reaches :data:`ORACLE_PATCH_REACH` from its centre (at least 5 cells) unless
    ``patch_size`` [cells, odd] is given.
    """
    if patch_size is None:
        patch_size = 2 * max(5, int(round(ORACLE_PATCH_REACH / resolution))) + 1
    spec = FeatureSpec("raw", patch_size=int(patch_size), resolution=float(resolution))
    return OracleModel("oracle", spec, {}, config or OracleConfig())
