"""Gymnasium registration: ``import meia.envs`` then ``gymnasium.make("meia/Cafe-v0")``.

``gymnasium.make("meia.envs:meia/Cafe-v0")`` imports this module itself.
"""

from gymnasium.envs.registration import register, registry

ENV_ID = "meia/Cafe-v0"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="meia.eval.gym_env:CafeEnv", max_episode_steps=30)
