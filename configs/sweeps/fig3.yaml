# The paper's figure 3 (ICCAS 2023 §6, fig. 3; docs/cluster.md, docs/results.md): every preset of
# its three panels x 3 seeds, and the three panels drawn from the finished runs.
#   (a) ablation:   areq, areq_wo_atten, areq_wo_sgeo
#   (b) UTD:        areq (UTD 3), areq_wo_re (UTD 3), areq_wo_re_utd1 (4x the env steps)
#   (c) comparison: areq, qplex, areq_wo_re (labelled QMIX), areq_vdn
# Run:  build/areq sweep run --sweep fig3 --scale quick [--backend slurm ...]
name: fig3
presets: [areq, areq_wo_atten, areq_wo_sgeo, areq_wo_re, areq_wo_re_utd1, qplex, areq_vdn]
seeds: 3
# Checkpoints hold the replay buffer, so that a preempted and resumed run has exactly the
# metrics of the same run uninterrupted (DESIGN §8).
set: {save_buffer: true}
default_scale: quick
scales:
  # A test of the sweep itself: the small scenario, a few hundred env steps.
  smoke:
    scenario: small
    set: {t_max: 800, test_interval: 400, test_nepisode: 4, log_interval: 400,
          save_interval: 400, batch_size: 4, buffer_size: 64}
    presets:
      areq_wo_re_utd1: {t_max: 1600}
  # A tenth of the paper's budget: 150k env steps per run (600k for UTD 1).
  quick:
    set: {t_max: 150000, save_interval: 50000}
    presets:
      areq_wo_re_utd1: {t_max: 600000}
  # The paper's budget: 1.5M env steps per run (the UTD-1 ablation 6M, its preset's t_max).
  # Every checkpoint of a finished run is evaluated on 512 test episodes (RUN/eval_512.csv),
  # and the panels and summary.md are drawn from those (docs/results.md: 32 are too noisy).
  paper:
    eval_episodes: 512
    set: {t_max: 1500000, save_interval: 100000}
    presets:
      areq_wo_re_utd1: {t_max: 6000000}
figures:
  - file: fig3a_ablation.png
    title: "(a) ablation ({scale})"
    presets: [areq, areq_wo_atten, areq_wo_sgeo]
  - file: fig3b_utd.png
    title: "(b) UTD ({scale})"
    presets: [areq, areq_wo_re, areq_wo_re_utd1]
  - file: fig3c_comparison.png
    title: "(c) comparison ({scale})"
    presets: [areq, qplex, areq_wo_re, areq_vdn]
    labels: {areq_wo_re: "QMIX (areq_wo_re)"}
# The paper's claims (§6.1, §6.2), checked by `sweep report` on the finished runs (SWEEP/claims.md;
# the rules: docs/cluster.md "Claims"). At paper scale the values are the 512-episode test
# success of each run's final checkpoint.
claims:
  - claim: "the attention-based network structure improves the averaged performance of AREQ"
    higher: areq
    than: [areq_wo_atten]
  - claim: "AREQ-wo-s-geo ... suffers from large variance of performance in general"
    steadier: areq
    than: [areq_wo_sgeo]
  # The UTD-1 runs (4x the env steps) at the env steps where areq's runs end.
  - claim: "randomized ensemble method improves the robustness to high UTD settings"
    higher: areq
    than: [areq_wo_re, areq_wo_re_utd1]
    same_steps: true
  - claim: "QPLEX and AREQ-VDN have significantly larger variance of their performance compared to AREQ"
    steadier: areq
    than: [qplex, areq_vdn]
  - claim: "QMIX converges in a low score"
    higher: areq
    than: [areq_wo_re]
