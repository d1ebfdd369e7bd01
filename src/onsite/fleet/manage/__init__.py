"""Managing a local fleet: starting and stopping its processes, its state file, its router."""
