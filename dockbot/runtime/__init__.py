"""What deployment loads and runs, apart from the trainers.

The trained vision model, eye and policy with their loaders and config schemas, the whole network in the
loop, tracking and the read-out's calibration. Nothing here imports :mod:`dockbot.phases`; the trainers,
the robots and the benches import this.
"""
