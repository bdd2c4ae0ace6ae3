# AREQ-VDN (paper §6.2): AREQ with a VDN (sum) mixer, which uses no state.
name: areq_vdn
agent: attention
ensemble_size: 4
ensemble_subset: 2
mixer: vdn
state_parts: []
utd: 3
t_max: 1500000
