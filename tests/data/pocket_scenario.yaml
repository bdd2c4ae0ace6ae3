# A fixed-map scenario for the tests: the pocket map beside this file.
name: pocket
n_agents: 2
n_goals: 3
map_file: pocket.txt
episode_limit: 20
