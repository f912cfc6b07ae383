"""The simulated ArduPilot: a vehicle that flies missions as the autopilot does (``vehicle``)
and a mock autopilot speaking MAVLink on loopback (``mock_autopilot``), for ``simulate``, for
users who test a ground station against it, and for this project's tests."""
