"""gamellm.llm."""
