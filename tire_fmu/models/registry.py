"""The registry of tire models that the FMU and the runners can expose behind :mod:`tire_fmu.interface`.

A model is a class following :class:`tire_fmu.interface.TireModel`, built from a parameter set and a
:class:`~tire_fmu.models.config.ModelConfig`.  Adding a model (for example a rigid-ring-only model) is one
entry here: the instance, the FMU slave (built with ``tire-fmu build --model NAME``) and the runners find it
by name.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..interface import TireModel
from ..parameters import TireParameters
from .config import ModelConfig


@dataclass(frozen=True)
class ModelEntry:
    """One registered model.

    Attributes:
        name: registry key.
        fmu_name: FMI model identifier of its FMU (the FMU file is ``<fmu_name>.fmu``).
        factory: ``factory(params, config) -> TireModel``.
        description: one line (the FMU's description).
    """

    name: str
    fmu_name: str
    factory: Callable[[TireParameters, ModelConfig], TireModel]
    description: str


def _coupled(params: TireParameters, config: ModelConfig) -> TireModel:
    from .out_of_plane import OutOfPlaneTireModel

    return OutOfPlaneTireModel(params, config)


def _in_plane(params: TireParameters, config: ModelConfig) -> TireModel:
    from .coupled import CoupledTireModel

    return CoupledTireModel(params, config)


#: "coupled" (the FMU's model, the key the build writes into the FMU) is the coupled ring with the out-of-plane
#: layer (issue 22, :mod:`.out_of_plane`): with zero lateral velocity, camber and yaw rate its in-plane outputs are
#: the in-plane model's bit for bit.  "in_plane" is the in-plane model alone (the out-of-plane outputs stay 0).
MODELS: dict[str, ModelEntry] = {
    "coupled": ModelEntry("coupled", "TireRing", _coupled,
                          "Coupled rigid-flexible ring tire model (205/55R16 thesis model) with the out-of-plane "
                          "rigid ring and lateral brush; TYDEX C-axis at the wheel centre, x forward, y left, z up, "
                          "SI units"),
    "in_plane": ModelEntry("in_plane", "TireRingInPlane", _in_plane,
                           "Coupled rigid-flexible ring tire model, in-plane only (205/55R16 thesis model); TYDEX "
                           "C-axis at the wheel centre, x forward, z up, SI units"),
}

DEFAULT_MODEL = "coupled"


def model_entry(name: str) -> ModelEntry:
    """The registry entry called ``name`` (ValueError naming the known ones otherwise)."""
    try:
        return MODELS[name]
    except KeyError:
        raise ValueError(f"unknown tire model {name!r}; known: {sorted(MODELS)}") from None


def create_model(name: str, params: TireParameters, config: ModelConfig) -> TireModel:
    """Build the model ``name`` for a parameter set and a configuration."""
    return model_entry(name).factory(params, config)
