# AREQ with move hints (not in the paper): the `areq_tdl` preset (TD(lambda) targets, clip 5000)
# with PRIMAL2-style shortest-path hints appended to goal_dist, per sector and move, from the
# maze paths of the whole map (docs/environment.md, "Extra global observations"). Global map
# knowledge beyond the paper's observation; the first setting measured here to pass 0.9 test
# success within 1.5M env steps (three seeds: 0.963 / 0.936 / 0.930 final on 512 test episodes,
# first >= 0.9 at 600-700k; measured 2026-12-15; docs/findings.md, "Move hints").
name: areq_hints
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
  move_hints_paths: map
