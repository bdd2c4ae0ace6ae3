# A small GAP scenario for quick tests: 2 agents, 4 goals, size 10 (side 13).
name: small
n_agents: 2
n_goals: 4
size: 10
density: [0.2, 0.4]
wall_components: [1, 8]
go_straight: 0.8
fov: 11
max_local_goals: 16
episode_limit: 50
