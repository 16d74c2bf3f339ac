"""Model files: save and load foothold models with the features they were trained on.

Two formats, chosen by the file suffix:

- ``.json`` — :class:`~hexopt.learning.model.L1LogisticModel` (small and readable; the shipped
  default model is one): ``{"format": "hexopt-foothold-model", "version": 1, "kind":
  "l1_logistic", "name", "spec": {kind, patch_size, relative_to_centre, resolution, bank, h,
  bank_checksum}, "weights", "intercept", "lam", "info"}``.
- ``.joblib`` — :class:`~hexopt.learning.model.ForestModel`: the same header as a dict plus the
  fitted scikit-learn estimator, written by ``joblib`` (a pickle: load only files you trust).

Loading checks the format, and for template models that the shipped template bank still has
the checksum recorded at training (:class:`~hexopt.errors.ModelMismatchError` otherwise).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from hexopt.errors import InputFileError, ModelMismatchError
from hexopt.io.atomic import write_atomic, write_json_atomic
from hexopt.learning.model import (
    FeatureSpec,
    FootholdModel,
    ForestModel,
    L1LogisticModel,
    OracleModel,
)

FORMAT = "hexopt-foothold-model"
VERSION = 1
MODELS_DIR = Path(__file__).resolve().parent / "models"
DEFAULT_MODEL = MODELS_DIR / "default.json"
#: Shipped models loadable by name (``--model NAME``, a problem's ``[costmap] model``).
SHIPPED_MODELS = {"rl": MODELS_DIR / "rl.json"}


def _header(model: FootholdModel) -> dict[str, Any]:
    return {
        "format": FORMAT,
        "version": VERSION,
        "kind": model.kind,
        "name": model.name,
        "spec": model.spec.to_dict(),
        "info": model.info,
    }


def save_model(model: FootholdModel, path: str | Path) -> Path:
    """Write ``model`` to ``path`` atomically (``.json`` for L1-LR, ``.joblib`` for forests).

    Raises:
        InputFileError: the suffix does not suit the model (or the oracle, which has no file).
        OutputError: the folder cannot be written.

    """
    target = Path(path)
    if isinstance(model, L1LogisticModel):
        if target.suffix != ".json":
            raise InputFileError(target, "an L1-LR model is saved as .json", hint="use .json")
        data = {**_header(model), "weights": model.weights, "intercept": model.intercept}
        data["lam"] = model.lam
        return write_json_atomic(target, data)
    if isinstance(model, ForestModel):
        if target.suffix != ".joblib":
            raise InputFileError(target, "a forest model is saved as .joblib", hint="use .joblib")
        import joblib

        payload = {**_header(model), "estimator": model.estimator}
        return write_atomic(target, lambda tmp: joblib.dump(payload, tmp, compress=3))
    if isinstance(model, OracleModel):
        raise InputFileError(target, "the oracle is a rule, not a file", hint="use --model oracle")
    raise InputFileError(target, f"cannot save a model of type {type(model).__name__}")


def _check_header(path: Path, data: Any) -> dict[str, Any]:
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputFileError(path, "not a hexopt foothold model file")
    if data.get("version") != VERSION:
        raise InputFileError(
            path,
            f"model file version {data.get('version')!r}, this hexopt reads {VERSION}",
            hint="retrain the model with this version of hexopt",
        )
    return data


def _spec(path: Path, data: dict[str, Any]) -> FeatureSpec:
    try:
        spec = FeatureSpec(**data["spec"])
    except (KeyError, TypeError) as exc:
        raise InputFileError(path, f"model file has no valid 'spec': {exc}") from exc
    if spec.kind != "raw":
        try:
            spec.template_bank()
        except ModelMismatchError as exc:
            raise ModelMismatchError(f"{path}: {exc.message}", hint=exc.hint) from exc
    return spec


def load_model(path: str | Path) -> FootholdModel:
    """Read a model file written by :func:`save_model`.

    Raises:
        InputFileError: missing, unreadable or not a hexopt model file.
        ModelMismatchError: its template bank differs from the shipped bank of that name.

    """
    source = Path(path)
    if not source.is_file():
        raise InputFileError(source, "model file not found", hint="train one or omit --model")
    if source.suffix == ".json":
        try:
            data = _check_header(source, json.loads(source.read_text()))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise InputFileError(source, f"not valid JSON: {exc}") from exc
        if data.get("kind") != "l1_logistic":
            raise InputFileError(source, f"unknown model kind {data.get('kind')!r} in .json")
        spec = _spec(source, data)
        weights = np.asarray(data["weights"], dtype=np.float64)
        from hexopt.features.robust import N_STATISTICS

        n_bank = len(spec.template_bank()) if spec.bank is not None else weights.size
        expected = 2 * n_bank + N_STATISTICS if spec.kind == "robust" else n_bank
        if weights.size != expected:
            raise ModelMismatchError(
                f"{source}: {weights.size} weights for {spec.kind} features of the "
                f"{spec.bank!r} bank of {len(spec.template_bank())} templates"
            )
        return L1LogisticModel(
            data["name"],
            spec,
            data.get("info", {}),
            weights,
            float(data["intercept"]),
            float(data["lam"]),
        )
    if source.suffix == ".joblib":
        import joblib

        try:
            data = _check_header(source, joblib.load(source))
        except (OSError, EOFError, ValueError, KeyError) as exc:
            raise InputFileError(source, f"cannot read the joblib file: {exc}") from exc
        spec = _spec(source, data)
        return ForestModel(data["name"], spec, data.get("info", {}), data["estimator"])
    raise InputFileError(source, "unknown model file suffix", hint="use .json or .joblib")


def load_default_model() -> FootholdModel:
    """Return the L1-LR model shipped with hexopt (``hexopt/learning/models/default.json``).

    Raises:
        InputFileError: the shipped file is missing (a broken installation).

    """
    if not DEFAULT_MODEL.is_file():
        raise InputFileError(
            DEFAULT_MODEL,
            "the shipped default foothold model is missing",
            hint="reinstall hexopt, or rebuild it with `hexopt experiments default-model`",
        )
    return load_model(DEFAULT_MODEL)
