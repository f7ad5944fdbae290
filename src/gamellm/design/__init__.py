"""gamellm.design."""
