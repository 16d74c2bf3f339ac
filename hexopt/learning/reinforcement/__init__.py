"""Reinforcement learning of the terrain cost from simulated walks (the report's third learner).

Episodes on random terrains (:mod:`hexopt.terrain.families`, :mod:`.terrain_sets`,
:mod:`.episodes`) choose footsteps among the
footstep search's expansion by a value function linear in the template features under each
foot (:mod:`.value_function`); each step is simulated in MuJoCo
(:mod:`hexopt.sim.stepping`) and rewarded by its stability (:mod:`.rewards`); each landed
foot's own return (whether it held) trains the terrain weights, the returns of the two
variants (:mod:`.returns`) the rest of the value, by gradient descent, and the terrain cost
is extracted from it (:mod:`.extraction`) as a foothold model file. :func:`learn`
(:mod:`.learner`) runs it all; ``hexopt learn rl`` is its command.
"""

from hexopt.learning.reinforcement.learner import LearnerConfig, learn

__all__ = ["LearnerConfig", "learn"]
