"""One full-model run: the time loop and everything it keeps (no scene files, no writers).

    driver       ``run(params)``: adaptive steps, checkpoints, frames, the RunResult
    history      samples, h_min (one definition), rebound, restitution
    checkpoint   the versioned, sealed checkpoint record
    result_file  a finished run's result as a sealed record (no pickle)
    records      the plain records shared by the driver, the scenes, the writers and the CLI
    validate     the checks of a run's parameters, for the driver and the scene parser
    diagnostics  gap, centre of mass, the §4.2 bottom-shape fit, profiles
"""
