"""atepomdp: intention inference with Action Trajectory Encapsulated POMDPs.

The data flow, one module (or package) per arrow:
layouts -> behaviours -> ate (models) -> pomdpfile -> solver -> policy -> belief
-> simulation -> experiment -> report.
"""

from __future__ import annotations

__version__ = "0.1.0"
