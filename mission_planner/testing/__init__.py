"""Test helpers shipped with the package: contract checkers, the mock autopilot, GTSPLIB reader."""
