"""Closed-loop control shared by both robot families.

``pid`` holds the discrete PID block (set-up model, state, step functions), ``signals`` the
feedback signals each family's simulation state offers, ``tuning`` the step-response
metrics; each family's controllers live in their own module beside them.
"""
