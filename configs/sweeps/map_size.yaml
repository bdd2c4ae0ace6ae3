# Where the paper's observation suffices (docs/results.md, the section of that name): the paper's
# AREQ (areq), the best setting with the paper's observation (areq_tdl) and with move hints added
# (areq_hints) on the default scenario (4 agents, 10 goals) at map sizes 20 (the default), 16 and
# 12, 2 seeds each.
# Run:  build/areq sweep run --sweep map_size --scale paper [--backend slurm ...]
# (areq at 20 is fig3's areq; only its 12 and 16 runs:  --presets areq --grid 'env.size=[12, 16]')
name: map_size
presets: [areq, areq_hints, areq_tdl]
seeds: 2
grid: {env.size: [20, 16, 12]}
# Checkpoints hold the replay buffer, so that a preempted and resumed run has exactly the
# metrics of the same run uninterrupted (DESIGN §8).
set: {save_buffer: true}
default_scale: paper
scales:
  # A test of the sweep itself: a few hundred env steps.
  smoke:
    set: {t_max: 800, test_interval: 400, test_nepisode: 4, log_interval: 400,
          save_interval: 400, batch_size: 4, buffer_size: 64}
  # The paper's budget: 1.5M env steps per run; every checkpoint then on 512 test episodes
  # (RUN/eval_512.csv), from which the report draws.
  paper:
    eval_episodes: 512
    set: {t_max: 1500000, save_interval: 100000}
