r"""The replay controller: the trajectory's torques as feed-forward plus joint PD tracking.

.. math::

    \tau = \tau_{ff}(t) + K_p (q_{ref}(t) - q) + K_d (\dot q_{ref}(t) - \dot q),
    \qquad K_p = k_p \, \tau_{max}, \; K_d = k_d \, \tau_{max}

per joint, clipped by the motors at the URDF effort limit :math:`\tau_{max}`. MuJoCo computes
the law itself (:func:`configure_joint_servos` makes each motor an affine servo
:math:`\tau = K_p u - K_p q - K_d \dot q` and :func:`servo_commands` turns the references into
the command :math:`u = q_{ref} + (\tau_{ff} + K_d \dot q_{ref}) / K_p`), so the damping is
integrated implicitly and the Python loop only copies one command row per step. The gains are
set relative to each joint's effort limit (one pair of numbers for every joint, robot and
problem), so a joint saturates at the same tracking error whatever its size; nothing is tuned
per problem. The base is not actuated: only the feed-forward torques and the ground can keep
it on its path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError

CONTROLLERS = ("ff+pd", "pd", "ff")


@dataclass(frozen=True)
class ReplayGains:
    """Joint PD gains of the replay, relative to each joint's effort limit.

    Attributes:
        kp: Stiffness per N·m of effort limit [1/rad]: the PD alone saturates the motor at an
            error of ``1 / kp`` rad (15 → 0.067 rad, 3.8°; the Snake Monster's knee:
            195 N·m/rad, its J2 pitch: 300 N·m/rad).
        kd: Damping per N·m of effort limit [s/rad] (0.15 → the knee: 1.95 N·m·s/rad).

    Chosen once, on ``problems/default.toml`` only (kp ∈ {2, 5, 10, 15, 25}: body error 3.8,
    2.0, 0.8, 0.5 cm and unstable; kd = kp / 100 — kd = kp / 50 at kp = 25 is unstable at the
    0.5 ms step); every other problem is held out from this choice.
    """

    kp: float = 15.0
    kd: float = 0.15

    def __post_init__(self) -> None:
        for name in ("kp", "kd"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ConfigError(name, value, "gains must be finite and >= 0")


def check_controller(name: str) -> str:
    """Return ``name`` if it is a known controller.

    Raises:
        ConfigError: not one of :data:`CONTROLLERS`.

    """
    if name not in CONTROLLERS:
        raise ConfigError(
            "controller",
            name,
            f"must be one of {', '.join(CONTROLLERS)}",
            hint="ff+pd is the default",
        )
    return name


def joint_gains(
    controller: str, gains: ReplayGains, tau_max: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-joint ``(Kp [N·m/rad], Kd [N·m·s/rad])`` of ``controller`` (zeros for ``"ff"``)."""
    check_controller(controller)
    scale = 0.0 if controller == "ff" else 1.0
    return scale * gains.kp * tau_max, scale * gains.kd * tau_max


def configure_joint_servos(sim: Any, kp: NDArray[np.float64], kd: NDArray[np.float64]) -> None:
    """Make every motor of ``sim.model`` the servo ``τ = Kp u − Kp q − Kd q̇``.

    With ``Kp = 0`` the motor is a plain torque source, ``τ = u``. The force stays clipped at
    the effort limit. This sets the model's actuator parameters: call it before every run that
    uses the model.
    """
    model = sim.model
    for a, p, d in zip(sim.actuator_index, kp, kd):
        model.actuator_gaintype[a] = mujoco.mjtGain.mjGAIN_FIXED
        model.actuator_biastype[a] = mujoco.mjtBias.mjBIAS_AFFINE
        model.actuator_gainprm[a, :] = 0.0
        model.actuator_biasprm[a, :] = 0.0
        model.actuator_gainprm[a, 0] = p if p > 0 else 1.0
        model.actuator_biasprm[a, 1:3] = (-p, -d)


def servo_commands(
    kp: NDArray[np.float64],
    kd: NDArray[np.float64],
    q_ref: NDArray[np.float64],
    v_ref: NDArray[np.float64],
    tau_ff: NDArray[np.float64],
) -> NDArray[np.float64]:
    """``[n, nj]`` servo commands ``u`` giving ``τ = τ_ff + Kp (q_ref − q) + Kd (v_ref − q̇)``."""
    safe = np.where(kp > 0, kp, 1.0)
    return np.where(kp > 0, q_ref + (tau_ff + kd * v_ref) / safe, tau_ff)
