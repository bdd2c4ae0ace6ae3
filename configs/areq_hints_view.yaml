# AREQ with in-view move hints (not in the paper): `areq_hints` with the hints computed from the
# paths inside each agent's own FOV window, so they add no information to the paper's
# observation, only the route through the visible walls (docs/environment.md, "Extra global
# observations"). It learns faster than areq_tdl early and ends a little above it (seeds 0 and
# 1: 0.807 and 0.836 on 512 test episodes, against 0.785 and 0.789; measured 2026-12-15;
# docs/findings.md, "Move hints").
name: areq_hints_view
agent: attention
ensemble_size: 4
ensemble_subset: 2
mixer: qmix
state_parts: [geodesic, map]
utd: 3
td_lambda: 0.6
t_max: 1500000
grad_norm_clip: 5000
env:
  goal_dist_move_hints: true
  move_hints_paths: view
