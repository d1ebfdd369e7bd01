"""A run on the fleet: the Fleet provider, remote robots, the journal, resume, the report."""
