"""gamellm.planners."""
