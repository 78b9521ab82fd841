"""PDDL: the grammar, the parser, the lifted model and its semantic checks.

>>> from planner.pddl import load
>>> domain, problem = load("domain.pddl", "p01.pddl")  # doctest: +SKIP
"""

from planner.pddl.checks import check_domain, check_problem
from planner.pddl.parser import (SUPPORTED_REQUIREMENTS, load, parse_domain,
                                 parse_domain_file, parse_problem, parse_problem_file)

__all__ = ["SUPPORTED_REQUIREMENTS", "check_domain", "check_problem", "load", "parse_domain",
           "parse_domain_file", "parse_problem", "parse_problem_file"]
