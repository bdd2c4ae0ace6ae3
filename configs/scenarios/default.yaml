# The default GAP scenario. The paper's values (ICCAS 2023 §4.1-4.3, §6): 10 goals, an 11x11
# view, 50 steps, the reward weights, PRIMAL2's maze generator. This project's choices, where
# the paper gives none: 4 agents, size 20 (side 2*floor(20/2)+3 = 23) and the wall settings
# below. docs/results.md, "The setting".
name: default
n_agents: 4
n_goals: 10
size: 20                 # one number, or [min, max] drawn per map
density: [0.2, 0.4]      # PRIMAL2 wall density, drawn per map
wall_components: [1, 8]  # random-walk length of each wall seed, drawn per map
go_straight: 0.8
fov: 11
max_local_goals: 16
episode_limit: 50
reward_step: -1.0
reward_goal: 5.0
reward_collision: -1.0
