"""The console server: FastAPI (REST + WebSocket + the web remote) and the Viser 3D view.

It knows only robot_core's contract (messages, codec, keys, config, kinematics) and bus:
every request it accepts is validated and published as a command; robot-core acts on it.
"""
