"""Whole studies, one sub-package each, all of one shape (protocol, trial, metrics, statistics,
figures, report, study): protocols run on simulated subjects, then analysed and reported.

Above :mod:`teleoplab.analysis` in the direction of dependencies (a study both simulates and
analyses); the console, the command line and the demo call these. :mod:`.executor` runs a
study's subjects in parallel and :mod:`.progress` shows one bar per running subject.
"""
