"""gamellm.experiments."""
