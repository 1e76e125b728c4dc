"""Fleet solver (§IV-C, Alg. 1): candidates, eq. (21), exact search, schedule, baselines."""
from core.fleet.candidate import Candidate, load_library, parse_library
from core.fleet.closed_form import SortiePlan, max_area, sortie_plan, time_for_area
from core.fleet.homogeneous import HomogeneousRow, best_homogeneous, format_table_ii, homogeneous_table
from core.fleet.problem import Excluded, FleetProblem, build_problem
from core.fleet.schedule import VehicleSchedule, check_schedule
from core.fleet.solve import FleetEntry, FleetSolution, solve_fleet

__all__ = [
    "Candidate", "Excluded", "HomogeneousRow", "best_homogeneous", "format_table_ii", "homogeneous_table",
    "FleetEntry", "FleetProblem", "FleetSolution", "SortiePlan",
    "VehicleSchedule", "build_problem", "check_schedule", "load_library", "max_area",
    "parse_library", "solve_fleet", "sortie_plan", "time_for_area",
]
