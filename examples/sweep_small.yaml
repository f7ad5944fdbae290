# A small sweep that runs anywhere in about two minutes with no model server: the two null
# models (schema-only answers, no judgement) against every planner of both tasks, two scorings
# of the LLM planners, and the baseline cost tuner on one scenario.
#
#   gamellm sweep examples/sweep_small.yaml --dry-run
#   gamellm sweep examples/sweep_small.yaml --out runs/sweep-small --workers 2
#   gamellm sweep examples/sweep_small.yaml --out runs/sweep-small --resume   # after a kill
#
# Format: docs/howto/sweeps.md. Replace the models with real ones (openai:MODEL@URL, local, ...) and
# raise the episode counts for results.
name: small
seed: 200000                  # episode i of every cell uses seed 200000 + i
models:
  first:
    spec: "null:first"
    concurrency: 4            # calls in flight at once, over the whole sweep
    calls_per_minute: 60000
    budget: 20000             # requests in all (re-asks included, cache hits free)
  random:
    spec: "null:random"
tasks:
  poacher:
    episodes: 100
    options: {samples: 8}     # the task's own flags (gamellm poacher --samples 8)
  transport:
    episodes: 8
grid:                         # lists expand to their product
  tasks: [poacher, transport]
  planners: [random, single, heuristic, game-rollout, oracle, direct-llm, game-llm]
  models: [first, random]     # models and design axes apply to the LLM planners only
  scoring: [greedy, expected]
exclude:
  - {planners: direct-llm, scoring: expected}
tuning:
  scenarios: [tune_force_overtake]
  tuners: [baseline]
  seeds: [0, 1]
  rounds: 8
