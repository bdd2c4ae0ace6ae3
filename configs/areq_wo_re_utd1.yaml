# AREQ-wo-RE at UTD 1 (paper §6.1, fig. 3b), trained for 6M env steps.
name: areq_wo_re_utd1
agent: attention
ensemble_size: 1
ensemble_subset: 1
mixer: qmix
state_parts: [geodesic, map]
utd: 1
t_max: 6000000
