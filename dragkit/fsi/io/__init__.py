"""The full model's edge: scene files, the runs' files, figures, sweeps (no FEM imports).

    scene               the ``model = "fsi"`` scene format, validated, one run per viscosity
    runs                every viscosity of a scene, here or on the executors; one writer a run
    worker              one run as a task for this process, a local worker or Dask
    output              series CSV, VTU frames with a ParaView index, profiles, run.json
    figures             the paper's Figs. 7, 8, 9 per run and Fig. 2 over the viscosities
    reduced_comparison  the reduced model of [compare], and its distance to the full model
"""
