# A huge GAP scenario for speed tests: 64 agents, 128 goals, size 80 (side 83).
name: huge
n_agents: 64
n_goals: 128
size: 80
density: [0.2, 0.4]
wall_components: [1, 8]
go_straight: 0.8
fov: 11
max_local_goals: 16
episode_limit: 50
