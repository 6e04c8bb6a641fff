"""Studies built on the solver: FEM against theory, accuracy against cost."""
