"""The full model: an elastic ball in a viscous fluid near the wall (paper §2.1, §4.2, §4.3).

A Lagrangian hyperelastic solid (:mod:`dragkit.solid`) coupled monolithically to
quasi-static Stokes flow on a fluid mesh that conforms to the current interface
(sharp interface, the gap resolved by the drag solver's gap-graded meshing).

Three layers, each importing only the ones below it (checked by import-linter):

    io         scenes (TOML), the run's files (CSV, VTU, ParaView index), figures, the
               viscosity sweep over local processes or Dask, one run as a worker task
    control    one run: the driver's time loop and step control, the history (h_min,
               rebound, restitution), checkpoints and stored results (sealed records),
               the parameters' checks, the records shared with io, the diagnostics
    numerics   the physics of one step: the fluid's Stokes blocks, the monolithic
               Newton system, the follower stiffness, its sparse solves, the fluid's
               transfer between meshes, the stepper

The rigid limit used to verify the driver is in :mod:`dragkit.testing`.
"""
