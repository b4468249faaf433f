"""The chapter 2 mimicry study (2.2-2.5): simulated people mimic the robot's motions, the
recordings are fitted with four models and the models compared by validation error.
"""
