# Rock-paper-scissors in the YAML form of the game file (payoffs listed in player order).
name: rock_paper_scissors
players: [First, Second]
actions:
  - [Rock, Paper, Scissors]
  - [Rock, Paper, Scissors]
payoffs:
  - [[0, -1, 1], [1, 0, -1], [-1, 1, 0]]
  - [[0, 1, -1], [-1, 0, 1], [1, -1, 0]]
