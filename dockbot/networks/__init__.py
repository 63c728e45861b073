"""The networks: each one an nn.Module with its local learning rules beside it."""
