# Phase where: the what-where associator learns to find the orange (Section 2.2). The preset is the where group.
name: where
log_every_steps: 100         # TensorBoard scalars: association error, validation localisation error
figure_every_steps: 1000     # TensorBoard images: Fig. 5 (relaxation) and Figs. 4b/c (lateral fields)
checkpoint_every_steps: 1000
scene_worker: true          # with a core to spare, a second process draws the scenes ahead (the same scenes)
hierarchy_threads: null      # torch threads while a deep eye's hierarchy learns (null: the run's torch_threads)
