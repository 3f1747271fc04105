"""The findings of the dissertation's §4.3: `framework` (cases, verdicts, the rule
adapter) and `rules` (each finding's rule, and `FINDINGS`, the table the report reads)."""

from __future__ import annotations

from atepomdp.report.findings.framework import Case, Finding, verdict
from atepomdp.report.findings.rules import FINDINGS

__all__ = ["FINDINGS", "Case", "Finding", "verdict"]
