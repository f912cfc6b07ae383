"""Test-only helpers shipped with the package: contract checkers, synthetic survey paths, the
GTSPLIB reader, recorded SITL tracks read back. The simulated vehicle and the mock autopilot
are a product package of their own (:mod:`mission_planner.sim`)."""
