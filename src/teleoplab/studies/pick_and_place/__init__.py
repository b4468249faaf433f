"""The chapter 5 pick-and-place study (5.3-5.4): blocks of trials under eight haptic feedback
conditions; sensor metrics, counted events and surveys, tested by repeated-measures ANOVA.
"""
