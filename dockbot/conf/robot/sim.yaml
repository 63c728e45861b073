# The built-in simulator: the trained network drives simulated robots in the docking world.
name: sim
