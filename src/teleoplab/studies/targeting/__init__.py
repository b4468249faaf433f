"""The chapter 3 targeting study (3.3-3.5): calibration, the targeting task under three motion
mappings, washout and surveys; trials scored, tested per metric and reported.
"""
