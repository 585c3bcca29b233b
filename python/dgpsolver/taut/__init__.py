"""`dgpsolver taut`: every equilibrium with a given group of taut cables.

solver   solve_taut, SolutionSet, TautResult, METHODS
report   the command's text table and JSON document
cli      the command line (not imported here)
"""

from .solver import METHODS, SolutionSet, TautResult, solve_taut

__all__ = ["METHODS", "SolutionSet", "TautResult", "solve_taut"]
