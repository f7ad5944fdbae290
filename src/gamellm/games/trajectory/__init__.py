"""gamellm.games.trajectory."""
