"""The robot side: one robot process, its server, its backend, its knowledge, its body."""
