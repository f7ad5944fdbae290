"""Model backends: scripted (test double), local (embedded llama.cpp), openai (any compatible
server), anthropic (optional extra)."""
