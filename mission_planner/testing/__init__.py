"""Test helpers shipped with the package: contract checkers, the mock autopilot (which can fly,
``mock_flight``), the simulated ArduPilot vehicle (``sim_vehicle``), GTSPLIB reader."""
