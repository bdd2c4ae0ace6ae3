# pymarl's VDN: FC+GRU+FC agent on the flattened observation with agent id and last action,
# sum mixer, RMSprop; UTD 3.
name: vdn_rnn
agent: rnn
ensemble_size: 1
ensemble_subset: 1
obs_agent_id: true
obs_last_action: true
mixer: vdn
state_parts: []
optimizer: rmsprop
utd: 3
t_max: 1500000
