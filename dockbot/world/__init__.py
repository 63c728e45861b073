"""The world: kinematics, outcomes and start poses (it knows no network)."""
