# A large GAP scenario: 8 agents, 20 goals, size 40 (side 43).
name: large
n_agents: 8
n_goals: 20
size: 40
density: [0.2, 0.4]
wall_components: [1, 8]
go_straight: 0.8
fov: 11
max_local_goals: 16
episode_limit: 100
