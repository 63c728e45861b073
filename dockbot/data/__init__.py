"""Training data of the vision phases: natural photographs and random camera-sized crops of them."""
