# AREQ with TD(lambda) targets (not in the paper): the `areq` preset with pymarl2's lambda-returns,
# lambda = 0.6, through the AREQ bootstrap value (docs/training.md), and a gradient-norm clip
# that does not bind. The best setting measured here with the paper's observation:
# docs/results.md; docs/findings.md, sections "Targets and TD(λ)" and "Gradient clipping".
name: areq_tdl
agent: attention
ensemble_size: 4
ensemble_subset: 2
mixer: qmix
state_parts: [geodesic, map]
utd: 3
td_lambda: 0.6
t_max: 1500000
# The logged gradient norms are 500-1900, so default.yaml's clip of 10 (pymarl's) rescaled every
# update by 50-100x; at 5000 it is only a guard against blow-ups. Three seeds: +0.04 test success
# at 1.5M (docs/findings.md, "Gradient clipping"). Runs named areq_tdl from before commit d008ad0
# (2026-12-14) used 10.
grad_norm_clip: 5000
