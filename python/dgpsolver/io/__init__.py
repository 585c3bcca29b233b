"""Files: the input of `dgpsolver solve` and its output.

    config   RobotConfig.txt (DGP-Solver's format), or the same data as .json or .toml
    output   the output folder and result.json (formats in schema.md); plots by dgpsolver.plotting

Nothing here imports a feature: output reads results through dgpsolver.protocols.
"""
