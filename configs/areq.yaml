# AREQ (paper §5): multi-head attention agent, N=4 ensemble members (one per head), in-target
# minimisation over M=2 random members per agent, QMIX mixer on [s_geodesic, s_map], UTD 3.
name: areq
agent: attention
ensemble_size: 4
ensemble_subset: 2
mixer: qmix
state_parts: [geodesic, map]
utd: 3
t_max: 1500000
