"""iastar: the improved A* of Processes 2024, 12(5), 855, with a visual debugger.

The distribution ships four packages: ``planner`` (the searches), ``maps``
(formats, the paper's maps, generators), ``viewer`` (the browser debugger) and
this one, which holds the command line and the benchmark suites.
"""

__version__ = "0.1.0"
