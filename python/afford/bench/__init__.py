"""Benchmark suites behind ``afford bench``; each returns a JSON-ready dict and prints a summary.

Every suite measures afford and the matching anchor of ``../shared/anchors`` side by side in one
run, so that ratios, not absolute times, carry the result on a shared, noisy machine.
"""
