"""dockbot: neural-vision robot docking (Weber, Wermter, Zochios), networks, world, training and robots."""
