"""The fleet runtime: every robot its own process over Zenoh, a world process, a coordinator.

``onsite robot serve`` runs ``robot_process.serve_robot``; ``onsite fleet up|down|status`` uses
``launcher``; ``onsite run --fleet`` calls ``coordinator.run_fleet``. Keys and messages are in
``protocol``. Zenoh is imported only when a session opens.
"""
