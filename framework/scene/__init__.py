"""The scene around the body: signed distances, the body's collision capsules and the arm's clearance."""
