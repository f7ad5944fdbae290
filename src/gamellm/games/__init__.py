"""gamellm.games."""
