"""Generate ``daisy_like.urdf``: a heavier, longer-legged, torque-tight hexapod.

Modelled on HEBI's Daisy (about 20 kg, 0.325 m femur and tibia, X8 actuators with 9–16 N·m
continuous torque). It is built by the Snake Monster's generator
(``robots/snake_monster/generate_urdf.py``, same leg layout, frames and sign conventions) with
the parameter set :data:`DAISY_LIKE` below; run ``python robots/daisy_like/generate_urdf.py``
after changing one (a test checks the committed URDF is this script's output). Inertias are
those of the simple shapes of that generator, combined with the parallel-axis theorem.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

HERE = Path(__file__).resolve().parent


def _load_hexapod_generator() -> ModuleType:
    """The Snake Monster's generator module (``robots/`` is not a package, so load by path)."""
    path = HERE.parent / "snake_monster" / "generate_urdf.py"
    spec = importlib.util.spec_from_file_location("snake_monster_generate_urdf", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses need their module registered
    spec.loader.exec_module(module)
    return module


hexapod = _load_hexapod_generator()

# --- parameter set [m, kg, kg m^2, rad, N m, rad/s] -----------------------------------------
DAISY_LIKE = hexapod.HexapodParameters(
    chassis_size=(0.48, 0.30, 0.10),
    chassis_mass=6.7,
    chassis_inertia=(0.0558, 0.1342, 0.1790),  # solid box of that size and mass
    hip_x=(0.20, 0.0, -0.20),
    hip_y=0.15,
    coxa=0.08,
    femur=0.325,
    femur_mass=0.45,
    femur_radius=0.02,
    tibia_out=0.03,
    tibia_down=0.325,
    tibia_mass=0.35,
    tibia_radius=0.015,
    foot_radius=0.025,
    foot_mass=0.05,
    # HEBI modules: model, mass, box (x, y, z), limit (+-), effort, velocity
    yaw_actuator=hexapod.Actuator("X8-9", 0.49, (0.110, 0.076, 0.045), 1.05, 9.0, 3.3),
    pitch_actuator=hexapod.Actuator("X8-16", 0.50, (0.110, 0.076, 0.045), 1.57, 16.0, 1.6),
    knee_actuator=hexapod.Actuator("X8-16", 0.50, (0.110, 0.076, 0.045), 1.57, 16.0, 1.6),
)
PROVENANCE = "(robots/snake_monster) with the parameter set of robots/daisy_like/generate_urdf.py"


def urdf_text() -> str:
    """Write the complete URDF document."""
    return hexapod.urdf_text(DAISY_LIKE, robot_name="daisy_like", provenance=PROVENANCE)


def main() -> int:
    """Write ``daisy_like.urdf`` next to this script (or print it with ``--stdout``)."""
    return hexapod.write_or_print(urdf_text(), HERE / "daisy_like.urdf")


if __name__ == "__main__":
    sys.exit(main())
