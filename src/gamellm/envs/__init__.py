"""gamellm.envs."""
