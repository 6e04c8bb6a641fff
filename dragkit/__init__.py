"""dragkit: Stokes drag of bodies approaching a plane wall."""
