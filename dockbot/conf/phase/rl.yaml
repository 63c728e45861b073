# Phase rl: TD actor-critic in the simulated world (Section 2.3). The algorithm preset is the rl group.
name: rl
log_every_env_steps: 20000      # TensorBoard scalars: success rate, trial length, outcomes, |delta|
figure_every_env_steps: 500000  # TensorBoard image of W^c and W^m laid out as in Fig. 6
checkpoint_every_env_steps: 2000000
collapse_env_steps: 100000      # a run in which no trial docks in this many env steps in a row has collapsed
                                # (its robots learnt to shun the table): it stops there and says so in its log
                                # and eval.json; null: never checked
eval:
  episodes: 1000   # greedy evaluation on this many seeded random starts at the end
  seed: 12345      # the fixed start set (the same one deploy.py and bench/ use)
  top_views: 3     # Fig. 7-style PNGs of the first evaluation episodes
