"""Generate ``daisy_like.urdf``: a heavier, longer-legged, torque-tight hexapod.

Modelled on HEBI's Daisy (about 20 kg, 0.325 m femur and tibia, X8 actuators with 9–16 N·m
continuous torque). It is built by the Snake Monster's generator
(``robots/snake_monster/generate_urdf.py``, same leg layout, frames and sign conventions) with
the parameter set below; run ``python robots/daisy_like/generate_urdf.py`` after changing one
(a test checks the committed URDF is this script's output). Inertias are those of the simple
shapes of that generator, combined with the parallel-axis theorem.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

HERE = Path(__file__).resolve().parent

# --- parameter set [m, kg, kg m^2, rad, N m, rad/s] -----------------------------------------
PARAMETERS = {
    "CHASSIS_SIZE": (0.48, 0.30, 0.10),
    "CHASSIS_MASS": 6.7,
    "CHASSIS_INERTIA": (0.0558, 0.1342, 0.1790),  # solid box of that size and mass
    "HIP_X": {"front": 0.20, "middle": 0.0, "rear": -0.20},
    "HIP_Y": 0.15,
    "COXA": 0.08,
    "FEMUR": 0.325,
    "FEMUR_MASS": 0.45,
    "FEMUR_RADIUS": 0.02,
    "TIBIA_OUT": 0.03,
    "TIBIA_DOWN": 0.325,
    "TIBIA_MASS": 0.35,
    "TIBIA_RADIUS": 0.015,
    "FOOT_RADIUS": 0.025,
    "FOOT_MASS": 0.05,
    # the generator's three actuator slots (J1 yaw, J2 pitch, J3 knee): HEBI X8-9 at the yaw,
    # X8-16 at pitch and knee; mass, box (x, y, z), limit (+-), effort, velocity
    "ACTUATORS": {
        "X5-4": (0.49, (0.110, 0.076, 0.045), 1.05, 9.0, 3.3),
        "X8-9": (0.50, (0.110, 0.076, 0.045), 1.57, 16.0, 1.6),
        "X5-9": (0.50, (0.110, 0.076, 0.045), 1.57, 16.0, 1.6),
    },
}


def _base_generator() -> ModuleType:
    path = HERE.parent / "snake_monster" / "generate_urdf.py"
    spec = importlib.util.spec_from_file_location("daisy_like_base_generator", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses need their module registered
    spec.loader.exec_module(module)
    return module


def urdf_text() -> str:
    """Write the complete URDF document."""
    gen = _base_generator()
    for name, value in PARAMETERS.items():
        setattr(gen, name, value)
    text = gen.urdf_text()
    origin = "(robots/snake_monster) with the parameter set of robots/daisy_like/generate_urdf.py"
    text = text.replace("from the Snake Monster parameter set", origin)
    return text.replace('<robot name="snake_monster">', '<robot name="daisy_like">')


def main() -> int:
    """Write ``daisy_like.urdf`` next to this script (or print it with ``--stdout``)."""
    text = urdf_text()
    if "--stdout" in sys.argv:
        sys.stdout.write(text)
    else:
        (HERE / "daisy_like.urdf").write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
