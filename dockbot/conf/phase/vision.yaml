# Phase vision: wake-sleep sparse coding of natural RGB images (Section 2.1). The preset is the vision group.
name: vision
log_every_steps: 200         # TensorBoard scalars: wake/sleep errors, active share, held-out error, kurtosis
figure_every_steps: 2000     # TensorBoard image of the receptive fields laid out on the sheet (Fig. 4a)
checkpoint_every_steps: 5000
sleep_beside: true           # with a core to spare, each sleep phase runs on a thread beside its wake phase (same result)
