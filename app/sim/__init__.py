"""The simulated scanner: scene files, labelled meshes, the cast scan and the ground truth."""
